// Frictional scaling over all mu at once (spec/model.md "Frictional scaling"):
// S = A(mu) (phi - phi_S(mu))^y_phi, P = B (phi - phi_S(mu))^y_phi_p with shared y_phi, y_phi_p, B.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "common/fit/fit_engine.hpp"
#include "common/fit/models.hpp"
#include "common/fit/residuals.hpp"
#include "common/fit/stability.hpp"

namespace sj::fit::detail {
namespace {

struct Obs {
  double phi, log_V, w;
};

struct Group {
  std::string label;
  double mu = 0;
  double phi_min = kInf;
  std::vector<Obs> S, P;
  std::set<double> phis;
};

enum Idx { kYphi, kYphiP, kB, kFirstMu };
constexpr double kLogLimit = 60;
constexpr double kMinGap = 1e-7;  // closest phi_S may come to the lowest point of its mu

struct Line {
  double slope = 0, intercept = 0, chi2 = kInf;
};

// Weighted straight line log V = intercept + slope log d, weights w^2.
Line fit_line(const std::vector<Obs>& obs, double phi_S) {
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const Obs& o : obs) {
    const double w2 = o.w * o.w, x = std::log(o.phi - phi_S);
    sw += w2, sx += w2 * x, sy += w2 * o.log_V, sxx += w2 * x * x, sxy += w2 * x * o.log_V;
  }
  Line l;
  const double det = sw * sxx - sx * sx;
  if (!(det > 0)) return l;
  l.slope = (sw * sxy - sx * sy) / det;
  l.intercept = (sy - l.slope * sx) / sw;
  l.chi2 = 0;
  for (const Obs& o : obs) {
    const double r = (l.intercept + l.slope * std::log(o.phi - phi_S) - o.log_V) * o.w;
    l.chi2 += r * r;
  }
  return l;
}

// Gap phi_min - phi_S of one mu that makes S and P most nearly straight in log-log, scanned on a
// log grid (straight lines with free slopes: a start, not the answer).
double best_gap(const Group& g) {
  double best = kInf, best_gap = 1e-2;
  for (int k = 0; k <= 48; ++k) {
    const double gap = std::pow(10.0, -6.0 + 6.0 * k / 48);
    const double phi_S = g.phi_min - gap;
    const double c = fit_line(g.S, phi_S).chi2 + (g.P.size() >= 2 ? fit_line(g.P, phi_S).chi2 : 0);
    if (c < best) best = c, best_gap = gap;
  }
  return best_gap;
}

std::vector<double> start_from_gaps(const std::vector<Group>& groups, const std::vector<double>& gaps) {
  std::vector<double> x(kFirstMu + 2 * groups.size());
  std::vector<double> yS, yP, bP;
  for (size_t g = 0; g < groups.size(); ++g) {
    const double phi_S = groups[g].phi_min - gaps[g];
    yS.push_back(fit_line(groups[g].S, phi_S).slope);
    if (groups[g].P.size() >= 2) yP.push_back(fit_line(groups[g].P, phi_S).slope);
  }
  x[kYphi] = std::clamp(median(yS), 0.1, 4.0);
  x[kYphiP] = std::clamp(yP.empty() ? x[kYphi] : median(yP), 0.1, 4.0);
  for (size_t g = 0; g < groups.size(); ++g) {
    const double phi_S = groups[g].phi_min - gaps[g];
    std::vector<double> a;
    for (const Obs& o : groups[g].S) a.push_back(o.log_V - x[kYphi] * std::log(o.phi - phi_S));
    for (const Obs& o : groups[g].P) bP.push_back(o.log_V - x[kYphiP] * std::log(o.phi - phi_S));
    x[kFirstMu + 2 * g] = std::log(gaps[g]);
    x[kFirstMu + 2 * g + 1] = std::clamp(median(a), -kLogLimit, kLogLimit);
  }
  x[kB] = std::clamp(bP.empty() ? 0.0 : median(bP), -kLogLimit, kLogLimit);
  return x;
}

struct GroupFit {
  std::vector<ParamDef> defs;
  Solution sol;
  double chi2 = kInf;
  int dof = 0;
};

// One LM fit of all mu groups from the scanned starts.
GroupFit solve_groups(const std::vector<Group>& groups) {
  GroupFit f;
  f.defs = {
      {"y_phi", Transform::kIdentity, 0.05, 5.0},
      {"y_phi_p", Transform::kIdentity, 0.05, 5.0},
      {"B", Transform::kExp, -kLogLimit, kLogLimit},
  };
  for (const Group& g : groups) {
    f.defs.push_back({"phi_S@" + g.label, Transform::kOffsetMinusExp, std::log(kMinGap), 0.0, g.phi_min});
    f.defs.push_back({"A@" + g.label, Transform::kExp, -kLogLimit, kLogLimit});
  }
  const Builder build = [&groups](ceres::Problem& pb, double* x) {
    using Cost = ceres::AutoDiffCostFunction<FrictionalResidual, 1, 1, 1, 1>;
    int n = 0;
    for (size_t g = 0; g < groups.size(); ++g) {
      double* t = &x[kFirstMu + 2 * g];
      for (const Obs& s : groups[g].S) {
        pb.AddResidualBlock(new Cost(new FrictionalResidual(s.phi, groups[g].phi_min, s.log_V, s.w)),
                            nullptr, t, t + 1, &x[kYphi]);
      }
      for (const Obs& p : groups[g].P) {
        pb.AddResidualBlock(new Cost(new FrictionalResidual(p.phi, groups[g].phi_min, p.log_V, p.w)),
                            nullptr, t, &x[kB], &x[kYphiP]);
      }
      n += int(groups[g].S.size() + groups[g].P.size());
    }
    return n;
  };
  std::vector<double> gaps;
  for (const Group& g : groups) gaps.push_back(best_gap(g));
  std::vector<std::vector<double>> starts;
  for (double factor : {1.0, 0.3, 3.0}) {
    std::vector<double> scaled;
    for (double gap : gaps) scaled.push_back(std::min(gap * factor, 1.0));
    starts.push_back(start_from_gaps(groups, scaled));
  }
  f.sol = solve_best(f.defs, starts, build);
  f.chi2 = 2 * f.sol.summary.final_cost;
  f.dof = f.sol.n_residuals - int(f.defs.size());
  return f;
}

// Removes the observations at the lowest phi of a group.
void drop_lowest(Group& g) {
  const double lowest = g.phi_min;
  auto at_lowest = [lowest](const Obs& o) { return o.phi == lowest; };
  g.S.erase(std::remove_if(g.S.begin(), g.S.end(), at_lowest), g.S.end());
  g.P.erase(std::remove_if(g.P.begin(), g.P.end(), at_lowest), g.P.end());
  g.phis.erase(lowest);
  g.phi_min = *g.phis.begin();
}

std::string mu_label(const Point& p) {
  if (!p.mu_text.empty()) return p.mu_text;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", p.mu);
  return buf;
}

FitResult fit_frictional(const std::vector<Point>& points, const FitOptions&) {
  const std::string model = "frictional";
  std::map<double, Group> by_mu;
  int skipped = 0, used = 0;
  std::vector<double> gd_used;
  for (const Point& p : points) {
    const bool base = std::isfinite(p.phi) && std::isfinite(p.mu);
    const bool has_S = base && std::isfinite(p.S) && p.S > 0 && std::isfinite(p.S_err) && p.S_err > 0;
    const bool has_P = base && std::isfinite(p.P) && p.P > 0 && std::isfinite(p.P_err) && p.P_err > 0;
    if (!has_S && !has_P) {
      ++skipped;
      continue;
    }
    Group& g = by_mu[p.mu];
    if (g.label.empty()) g.label = mu_label(p), g.mu = p.mu;
    if (has_S) g.S.push_back({p.phi, std::log(p.S), p.S / p.S_err});
    if (has_P) g.P.push_back({p.phi, std::log(p.P), p.P / p.P_err});
    g.phi_min = std::min(g.phi_min, p.phi);
    g.phis.insert(p.phi);
    ++used;
    if (std::isfinite(p.gamma_dot)) gd_used.push_back(p.gamma_dot);
  }
  const std::string skip_note =
      skipped ? "; skipped " + std::to_string(skipped) + " points without mu and S or P with errors"
              : "";
  const std::set<double> rates(gd_used.begin(), gd_used.end());
  if (rates.size() > 1) {
    return cannot_determine(model, "",
                            "the frictional law holds at one gamma_dot, but the points have " +
                                std::to_string(rates.size()) +
                                " distinct gamma_dot: select one with --gamma-dot-range" + skip_note,
                            used);
  }
  std::vector<Group> groups;
  size_t n_P = 0;
  for (auto& [mu, g] : by_mu) {
    std::set<double> s_phis;
    for (const Obs& s : g.S) s_phis.insert(s.phi);
    if (s_phis.size() < 3) {
      return cannot_determine(model, "",
                              "cannot determine phi_S@" + g.label + ", A@" + g.label + ": only " +
                                  std::to_string(s_phis.size()) + " distinct phi with S at mu = " +
                                  g.label + " (need 3)" + skip_note,
                              used);
    }
    n_P += g.P.size();
    groups.push_back(std::move(g));
  }
  if (groups.empty()) {
    return cannot_determine(model, "", "cannot determine any parameter: no points with S, S_err" + skip_note, 0);
  }
  if (n_P < 3) {
    return cannot_determine(model, "",
                            "cannot determine B, y_phi_p: only " + std::to_string(n_P) +
                                " points with P > 0 and P_err > 0 (need 3)" + skip_note,
                            used);
  }

  // A point below phi_S (where the power law has no value) shows up as the lowest point of its
  // mu dragging phi_S under it at a large cost. Drop such lowest points one at a time while that
  // lowers chi2 by more than kDropChi2 (a 5-sigma improvement for one point; a point that follows
  // the law lowers it by about 2) and at least 3 distinct phi stay.
  constexpr double kDropChi2 = 25;
  GroupFit best = solve_groups(groups);
  std::vector<std::string> dropped;
  while (best.dof > 0 && best.chi2 > 2.0 * best.dof) {
    double gain = kDropChi2;
    size_t drop_g = groups.size();
    GroupFit trial_best;
    for (size_t g = 0; g < groups.size(); ++g) {
      if (groups[g].phis.size() <= 3) continue;
      std::vector<Group> trial = groups;
      drop_lowest(trial[g]);
      GroupFit f = solve_groups(trial);
      if (best.chi2 - f.chi2 > gain) gain = best.chi2 - f.chi2, drop_g = g, trial_best = std::move(f);
    }
    if (drop_g == groups.size()) break;
    dropped.push_back("phi = " + fmt(groups[drop_g].phi_min) + " at mu = " + groups[drop_g].label);
    drop_lowest(groups[drop_g]);
    best = std::move(trial_best);
  }

  Estimate est = estimate(best.defs, best.sol);
  for (size_t g = 0; g < groups.size(); ++g) {
    if (best.sol.x[kFirstMu + 2 * g] <= std::log(kMinGap) + 1e-6) {
      est.notes.push_back("the lowest point at mu = " + groups[g].label + " (phi = " +
                          fmt(groups[g].phi_min) +
                          ") looks at or below phi_S: raise the lower end of --phi-range");
    }
  }
  std::vector<double> phi_fit, mu_fit;
  int n_fit = 0;
  for (const Group& g : groups) {
    for (double phi : g.phis) phi_fit.push_back(phi);
    mu_fit.push_back(g.mu);
    n_fit += int(g.phis.size());
  }
  FitResult r = make_result(model, "", best.defs, est, {}, n_fit);
  add_extent(r, "phi", phi_fit);
  add_extent(r, "mu", mu_fit);
  add_extent(r, "gamma_dot", gd_used);
  if (!dropped.empty()) {
    r.message += "; excluded as below phi_S (the power law fits the rest far better):";
    for (size_t k = 0; k < dropped.size(); ++k) r.message += (k ? ", " : " ") + dropped[k];
  }
  r.message += skip_note;
  return r;
}

std::optional<Error> check_options(const FitOptions& o) {
  if (o.phi_J) return Error{"phi_J", "the frictional model has no phi_J (it fits phi_S per mu)"};
  return std::nullopt;
}

double stratum(const Point& p) { return p.mu; }

// The power law is asymptotic at phi_S: keep each mu's points in the lowest 75%, 50% of its phi
// range (phi - phi_min(mu) <= f (phi_max(mu) - phi_min(mu))).
std::vector<ScanWindow> scan(const std::vector<Point>& pts, const FitResult&, const FitOptions&) {
  std::map<double, std::pair<double, double>> range;  // mu -> (phi_min, phi_max)
  for (const Point& p : pts) {
    auto [it, fresh] = range.try_emplace(p.mu, p.phi, p.phi);
    it->second.first = std::min(it->second.first, p.phi);
    it->second.second = std::max(it->second.second, p.phi);
  }
  std::vector<ScanWindow> out;
  for (int percent : {75, 50}) {
    ScanWindow w;
    w.label = "phi: lowest " + std::to_string(percent) + "% of each mu's phi range";
    for (const Point& p : pts) {
      const auto& [lo, hi] = range.at(p.mu);
      if (p.phi - lo <= (hi - lo) * percent / 100.0) w.points.push_back(p);
    }
    out.push_back(std::move(w));
  }
  return out;
}

}  // namespace

ModelInfo frictional_model() {
  ModelInfo m;
  m.name = "frictional";
  m.summary =
      "frictional power laws S = A(mu) (phi - phi_S(mu))^y_phi, P = B (...)^y_phi_p at "
      "one shear rate over all mu > 0";
  m.param_names = {"y_phi", "y_phi_p", "B", "phi_S@MU", "A@MU"};
  m.filter = {"sllod", MuFilter::kPositive};
  m.check_options = check_options;
  m.fit = fit_frictional;
  m.stratum = stratum;
  m.watched_params = {"y_phi", "y_phi_p"};
  m.scan = scan;
  m.profile = nullptr;  // no profile for this model
  return m;
}

}  // namespace sj::fit::detail
