// Plain-data state of a sheared 2D disk system, structure of arrays (spec/model.md "System").
// No behaviour here: operations take `const SystemState&` to read or `SystemState&` to write.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sj::dem {

// Tangential history of one frictional contact (spec/model.md "Contact forces"), i < j.
struct TangentialContact {
  int64_t i = 0;
  int64_t j = 0;
  double u_t = 0.0;  // accumulated stick displacement along t_ij
};

struct SystemState {
  // All disks have mass m = 1 (model.md), so momenta are also velocities.
  std::vector<double> x, y;      // centre positions, inside [0, L)
  std::vector<double> px, py;    // peculiar momenta (streaming part gamma_dot*y*e_x removed)
  std::vector<double> omega;     // spin, counter-clockwise; all zero for frictionless runs
  std::vector<double> diameter;  // sigma_i
  double L = 0.0;                // side of the square periodic box
  double strain = 0.0;           // accumulated shear strain gamma; LE offset = strain*L mod L
  double time = 0.0;
  std::vector<TangentialContact> contacts;  // history of frictional contacts (empty when mu = 0)

  std::size_t size() const { return x.size(); }
};

// Resizes every per-disk array to n (new entries zero).
inline void resize_state(SystemState& s, std::size_t n) {
  for (auto* v : {&s.x, &s.y, &s.px, &s.py, &s.omega, &s.diameter}) v->assign(n, 0.0);
}

}  // namespace sj::dem
