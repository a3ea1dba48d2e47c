// POINTS.csv reader (spec/interfaces.md "Fitting from a file"): header row, known columns in any
// order, extra columns ignored, empty cells missing; a bad cell names its line and column.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "common/fit/fit.hpp"

namespace sj::fit {
namespace {

constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

std::string trim(const std::string& s) {
  const char* ws = " \t\r";
  const size_t a = s.find_first_not_of(ws);
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(ws) - a + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

Error cell_error(int line, const std::string& column, const std::string& text, const char* what) {
  return Error{column,
               "line " + std::to_string(line) + ", column " + column + ": '" + text + "' " + what};
}

// A finite number, or missing when the cell is empty.
std::optional<Error> read_double(const std::string& text, int line, const std::string& column,
                                 double& out) {
  if (text.empty()) {
    out = kMissing;
    return std::nullopt;
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') return cell_error(line, column, text, "is not a number");
  if (!std::isfinite(v) || errno == ERANGE)
    return cell_error(line, column, text, "is not a finite number");
  out = v;
  return std::nullopt;
}

std::optional<Error> read_count(const std::string& text, int line, const std::string& column,
                                long long& out) {
  if (text.empty()) {
    out = 0;
    return std::nullopt;
  }
  double v = 0;
  if (auto e = read_double(text, line, column, v)) return e;
  if (v < 0 || v != std::floor(v) || v > 9e15) {
    return cell_error(line, column, text, "is not a non-negative integer");
  }
  out = static_cast<long long>(v);
  return std::nullopt;
}

const char* kColumns[] = {
    "phi",     "gamma_dot",         "mu",      "N",   "S", "S_err", "P", "P_err", "jammed_fraction",
    "samples", "samples_effective", "S_P_cov", "seed"};

// Rows of one point when the file has a seed column: same phi, gamma_dot, mu, N (exact values as
// read; a missing value is its own key).
using PointKey = std::tuple<double, double, double, long long>;
double key_of(double v) { return std::isnan(v) ? -1.0 : v; }

struct SeedRows {
  int first_line = 0;
  Point base;
  std::vector<SeedValue> seeds;
  std::set<long long> ids;
};

}  // namespace

Result<std::vector<Point>> parse_points_csv(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  std::map<std::string, size_t> col;  // known column -> cell index
  size_t n_cells = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!trim(line).empty()) break;
  }
  if (trim(line).empty()) return Error{"header", "the file is empty: a header row is required"};
  {
    const std::vector<std::string> header = split(line);
    n_cells = header.size();
    for (size_t i = 0; i < header.size(); ++i) {
      std::string name = header[i];
      if (i == 0 && name.rfind("\xEF\xBB\xBF", 0) == 0) name = name.substr(3);  // UTF-8 BOM
      for (const char* known : kColumns) {
        if (name != known) continue;
        if (col.count(name))
          return Error{name,
                       "line " + std::to_string(line_no) + ": column " + name + " appears twice"};
        col[name] = i;
      }
    }
    if (!col.count("phi"))
      return Error{"phi", "line " + std::to_string(line_no) + ": the header has no phi column"};
  }
  const bool by_seed = col.count("seed") > 0;
  std::vector<Point> points;
  std::vector<SeedRows> groups;  // by_seed: in order of first appearance
  std::map<PointKey, size_t> group_of;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != n_cells) {
      return Error{"", "line " + std::to_string(line_no) + ": " + std::to_string(cells.size()) +
                           " cells, but the header has " + std::to_string(n_cells)};
    }
    auto cell = [&](const char* name) -> std::string {
      auto it = col.find(name);
      return it == col.end() ? std::string() : cells[it->second];
    };
    Point p;
    struct DoubleColumn {
      const char* name;
      double* out;
    };
    const DoubleColumn doubles[] = {{"phi", &p.phi},
                                    {"gamma_dot", &p.gamma_dot},
                                    {"mu", &p.mu},
                                    {"S", &p.S},
                                    {"S_err", &p.S_err},
                                    {"P", &p.P},
                                    {"P_err", &p.P_err},
                                    {"jammed_fraction", &p.jammed_fraction},
                                    {"samples_effective", &p.samples_effective},
                                    {"S_P_cov", &p.S_P_cov}};
    for (const DoubleColumn& d : doubles) {
      if (auto e = read_double(cell(d.name), line_no, d.name, *d.out)) return *e;
    }
    if (auto e = read_count(cell("N"), line_no, "N", p.N)) return *e;
    if (auto e = read_count(cell("samples"), line_no, "samples", p.samples)) return *e;
    if (std::isnan(p.phi))
      return Error{"phi", "line " + std::to_string(line_no) + ", column phi: is empty"};
    p.mu_text = cell("mu");
    if (auto e = check_point(p)) {
      return Error{e->field,
                   "line " + std::to_string(line_no) + ", column " + e->field + ": " + e->message};
    }
    if (!by_seed) {
      points.push_back(std::move(p));
      continue;
    }
    long long seed = 0;
    if (cell("seed").empty()) {
      return Error{"seed", "line " + std::to_string(line_no) + ", column seed: is empty"};
    }
    if (auto e = read_count(cell("seed"), line_no, "seed", seed)) return *e;
    const PointKey key{p.phi, key_of(p.gamma_dot), key_of(p.mu), p.N};
    auto [it, fresh] = group_of.try_emplace(key, groups.size());
    if (fresh) groups.push_back({line_no, p, {}, {}});
    SeedRows& g = groups[it->second];
    if (!g.ids.insert(seed).second) {
      return Error{"seed", "line " + std::to_string(line_no) + ", column seed: seed " +
                               std::to_string(seed) +
                               " appears twice for this phi, gamma_dot, mu, N"};
    }
    g.seeds.push_back(
        {p.S, p.S_err, p.P, p.P_err, p.S_P_cov, p.jammed_fraction, p.samples, p.samples_effective});
  }
  // A point made of its seeds is held to the same ranges as a row (a combination can leave
  // them: an S_P_cov of rho * S_err * P_err beyond the largest double).
  for (SeedRows& g : groups) {
    Point p = point_from_seeds(g.base, std::move(g.seeds));
    if (auto e = check_point(p)) {
      return Error{e->field,
                   "line " + std::to_string(g.first_line) + ", column " + e->field +
                       ": the point's seeds together give a value out of range: " + e->message};
    }
    points.push_back(std::move(p));
  }
  return points;
}

Result<std::vector<Point>> read_points_csv(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Error{"POINTS.csv", "cannot open '" + path + "'"};
  std::ostringstream text;
  text << f.rdbuf();
  return parse_points_csv(text.str());
}

}  // namespace sj::fit
