// Aggregation of finished jobs into state points (GET /api/points): one row per protocol and
// (phi, gamma_dot, mu, N) over seeds; formulas in docs/service.md "Points".
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/fit/fit.hpp"
#include "server/protocol.hpp"
#include "server/store/job_store.hpp"

namespace sj::server {

struct Combined {
  double mean = 0, err = 0;
};

// One seed (job) of a point, as the per-seed CSV and the seed bootstrap see it.
struct SeedRow {
  int64_t job = 0, seed = 0;
  fit::SeedValue value;  // NaN: the job's summary did not report it
};

struct PointRow {
  double phi = 0, gamma_dot = 0, mu = 0;
  int64_t N = 0;
  std::string method;
  Protocol protocol;
  Combined S, P, S_kin, P_kin, z;
  std::optional<double> jammed_fraction;    // QS only
  int64_t samples = 0;                      // summed over seeds
  std::optional<double> samples_effective;  // summed over seeds; absent if no seed reported it
  std::optional<double> S_P_cov;            // absent if a seed lacks it
  std::vector<int64_t> job_ids;             // one per seed
  std::vector<SeedRow> seeds;               // in job id order
  fit::Point point;                         // sj::fit::point_from_seeds of the seeds
};

struct PointFilter {
  std::optional<std::string> method;
  std::optional<double> mu;
  std::optional<std::string> protocol;  // protocol id
};

// Mean of the seed means; error = max(sqrt(sum err_i^2)/n, seed scatter / sqrt(n))
// (sj::fit::combine_seed_means, the rule the fits' seed bootstrap uses too).
Combined combine(const std::vector<double>& means, const std::vector<double>& errs);

std::vector<PointRow> aggregate_points(const std::vector<DoneJob>& jobs, const PointFilter& f);

nlohmann::json to_json(const PointRow& p);
// The POINTS.csv columns of spec/interfaces.md, then samples_effective, S_P_cov, protocol; header
// first, doubles round-trip exact.
std::string to_csv(const std::vector<PointRow>& rows);
// One row per job (seed) with the point's columns plus seed and job (format=csv&per=seed).
std::string to_seed_csv(const std::vector<PointRow>& rows);
fit::Point to_fit_point(const PointRow& p);

}  // namespace sj::server
