// --init loading and its agreement checks with the job spec (init_config.hpp).
#include "worker/runner/init_config.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "common/h5/isolated_read.hpp"

namespace sj::worker {

double packing_fraction(const dem::SystemState& s) {
  double area = 0;
  for (double d : s.diameter) area += std::numbers::pi * d * d / 4.0;
  return area / (s.L * s.L);
}

Result<dem::SystemState> load_init_config(const std::string& path,
                                          const std::string& job_path,
                                          const spec::JobSpec& spec) {
  dem::SystemState s;
  try {
    s = h5::read_config_isolated(path);
  } catch (const h5::H5Error& e) {
    return Error{"--init", e.what()};
  }
  if (int64_t(s.size()) != spec.N) {
    return Error{"N", path + " holds N = " + std::to_string(s.size()) + " disks but " + job_path +
                          " has N = " + std::to_string(spec.N) + "; they must agree"};
  }
  const double phi_file = packing_fraction(s);
  if (std::fabs(phi_file - spec.phi) > kInitPhiRelTol * spec.phi) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  " has packing fraction %.10g but %s has phi = %.10g; they must agree within "
                  "%g relative",
                  phi_file, job_path.c_str(), spec.phi, kInitPhiRelTol);
    return Error{"phi", path + buf};
  }
  return s;
}

}  // namespace sj::worker
