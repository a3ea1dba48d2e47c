// The window scan and its instability rule (docs/fitting.md "Stability").
#include "common/fit/stability.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "common/fit/models.hpp"

namespace sj::fit::detail {
namespace {

std::vector<std::pair<std::string, ParamValue>> watched(const FitResult& r, const ModelInfo& m) {
  std::vector<std::pair<std::string, ParamValue>> out;
  for (const auto& [name, v] : r.params) {
    if (v.fixed) continue;
    if (std::find(m.watched_params.begin(), m.watched_params.end(), name) !=
        m.watched_params.end()) {
      out.emplace_back(name, v);
    }
  }
  return out;
}

}  // namespace

double param_value(const FitResult& r, const std::string& name) {
  for (const auto& [n, v] : r.params) {
    if (n == name) return v.value;
  }
  return std::nan("");
}

std::vector<ScanWindow> phi_windows(const std::vector<Point>& pts, double centre) {
  double h = 0;
  for (const Point& p : pts) h = std::max(h, std::fabs(p.phi - centre));
  std::vector<ScanWindow> out;
  for (int percent : {75, 50}) {
    const double half = h * percent / 100.0;
    ScanWindow w;
    w.label =
        "phi: " + std::to_string(percent) + "% of the half-width around phi_J = " + fmt(centre);
    w.window = {{"phi", {centre - half, centre + half}}};
    std::set<double> phis;
    for (const Point& p : pts) {
      if (std::fabs(p.phi - centre) <= half) w.points.push_back(p), phis.insert(p.phi);
    }
    if (phis.size() < kMinJudgedPhis) {
      w.judged = false;
      w.why_not_judged = std::to_string(phis.size()) + " distinct phi";
    }
    out.push_back(std::move(w));
  }
  return out;
}

void add_stability(const std::vector<Point>& window, const FitOptions& o, const ModelInfo& m,
                   FitResult& full) {
  Stability st;
  ScanEntry first;
  first.label = "full window";
  for (const auto& [key, range] : full.window) first.window.emplace_back(key, range);
  first.n_points = full.n_points;
  first.converged = full.converged;
  first.params = watched(full, m);
  st.scan.push_back(first);
  for (ScanWindow& w : m.scan(window, full, o)) {
    ScanEntry e;
    e.label = w.label;
    e.window = w.window;
    e.judged = w.judged;
    if (!w.judged) e.label += " (not judged: " + w.why_not_judged + ")";
    const FitResult r = m.fit(w.points, o);
    e.n_points = r.n_points;
    e.converged = r.converged;
    e.params = watched(r, m);
    st.scan.push_back(std::move(e));
  }
  for (const auto& [name, v0] : first.params) {
    bool moved = false;
    for (size_t k = 1; k < st.scan.size() && !moved; ++k) {
      const ScanEntry& e = st.scan[k];
      if (!e.converged || !e.judged) continue;
      for (const auto& [n, v] : e.params) {
        if (n != name || !std::isfinite(v.stderr_) || !std::isfinite(v0.stderr_)) continue;
        const double s = std::sqrt(std::max(v.stderr_ * v.stderr_ - v0.stderr_ * v0.stderr_,
                                            0.25 * v0.stderr_ * v0.stderr_));
        moved = std::fabs(v.value - v0.value) > kMoveSigmas * s;
      }
    }
    if (moved) st.moved.push_back(name);
  }
  st.unstable = !st.moved.empty();
  int failed = 0;
  for (const ScanEntry& e : st.scan) failed += !e.converged;
  full.message += "; stability scan: " + std::to_string(st.scan.size() - 1) + " narrowed windows";
  if (failed) full.message += " (" + std::to_string(failed) + " did not converge)";
  if (st.unstable) {
    full.message += ", UNSTABLE: ";
    for (size_t k = 0; k < st.moved.size(); ++k) full.message += (k ? ", " : "") + st.moved[k];
    full.message += " moved by more than " + fmt(kMoveSigmas) + " errors of the difference";
  } else {
    full.message += ", stable";
  }
  full.stability = std::move(st);
}

}  // namespace sj::fit::detail
