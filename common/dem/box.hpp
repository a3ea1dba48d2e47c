// The one owner of geometry: square periodic box with Lees-Edwards images (spec/model.md
// "Shear by SLLOD with Lees-Edwards boundaries"). The offset is kept in [0, L).
#pragma once
#include <cmath>

namespace sj::dem {

struct LeesEdwardsBox {
  double L = 0;
  double inv_L = 0;
  double half_L = 0;
  double offset = 0;  // x shift of the image row above: (strain mod 1) * L, in [0, L)

  LeesEdwardsBox() = default;
  LeesEdwardsBox(double side, double strain) : L(side), inv_L(1.0 / side), half_L(0.5 * side) {
    set_strain(strain);
  }

  // Reducing the strain mod 1 (not the offset mod L after many additions) keeps full precision
  // in arbitrarily long runs.
  void set_strain(double strain) {
    double frac = strain - std::floor(strain);
    offset = frac * L;
    if (offset >= L) offset -= L;
  }

  // Minimum image of r_i - r_j (model.md rule): crossing the y seam shifts x by the offset.
  // Inputs are differences of positions inside the box, so |dx| < 2L after the shift; branches
  // (rarely taken) beat floor here, and each branch mirrors the other, so (i,j) and (j,i) give
  // exactly opposite vectors: Newton's third law holds bitwise.
  void minimum_image(double& dx, double& dy) const {
    if (dy > half_L) {
      dy -= L;
      dx -= offset;
    } else if (dy < -half_L) {
      dy += L;
      dx += offset;
    }
    if (dx > half_L) {
      dx -= L;
      if (dx > half_L) dx -= L;
    } else if (dx < -half_L) {
      dx += L;
      if (dx < -half_L) dx += L;
    }
  }

  // Puts a position back into [0, L)^2. Leaving through y = L re-enters at y - L with x shifted
  // by -offset (and the mirror below); peculiar momenta are unchanged. The number of crossings k
  // comes from floor, so a displacement of several box lengths is handled like k single crossings.
  // Non-finite input is left alone (the engine reports it; a loop on inf would never end).
  void wrap(double& x, double& y) const {
    if (y >= 0 && y < L && x >= 0 && x < L) return;  // the common case, and NaN falls through
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    const double k = std::floor(y * inv_L);
    if (k != 0.0) {
      y -= k * L;
      x -= k * offset;
      if (y < 0) {  // round-off at the edges: one crossing fewer
        y += L;
        x += offset;
      } else if (y >= L) {
        y -= L;
        x -= offset;
      }
    }
    x -= L * std::floor(x * inv_L);
    if (x >= L) x -= L;  // floor round-off can leave x == L
    if (x < 0) x = 0;
  }
};

}  // namespace sj::dem
