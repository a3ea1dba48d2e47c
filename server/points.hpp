// Aggregation of finished jobs into state points (GET /api/points): one row per
// (phi, gamma_dot, mu, N, method) over seeds; formulas in docs/service.md "Points".
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/fit/fit.hpp"
#include "server/store/job_store.hpp"

namespace sj::server {

struct Combined {
  double mean = 0, err = 0;
};

struct PointRow {
  double phi = 0, gamma_dot = 0, mu = 0;
  int64_t N = 0;
  std::string method;
  Combined S, P, S_kin, P_kin, z;
  std::optional<double> jammed_fraction;  // QS only
  int64_t samples = 0;                    // summed over seeds
  std::vector<int64_t> job_ids;           // one per seed
};

struct PointFilter {
  std::optional<std::string> method;
  std::optional<double> mu;
};

// Mean of the seed means; error = max(sqrt(sum err_i^2)/n, seed scatter / sqrt(n)).
Combined combine(const std::vector<double>& means, const std::vector<double>& errs);

std::vector<PointRow> aggregate_points(const std::vector<DoneJob>& jobs, const PointFilter& f);

nlohmann::json to_json(const PointRow& p);
// Exactly the POINTS.csv columns of spec/interfaces.md, header first, doubles round-trip exact.
std::string to_csv(const std::vector<PointRow>& rows);
fit::Point to_fit_point(const PointRow& p);

}  // namespace sj::server
