// LeesEdwardsBox: minimum image across the sheared seam, wrapping, offset precision.
#include "common/dem/box.hpp"

#include <gtest/gtest.h>

using sj::dem::LeesEdwardsBox;

TEST(LeesEdwardsBox, OffsetIsStrainModOneTimesL) {
  LeesEdwardsBox box(10.0, 12.9);
  EXPECT_NEAR(box.offset, 9.0, 1e-12);
  box.set_strain(1e6 + 0.25);  // a very long run keeps the fraction exact
  EXPECT_DOUBLE_EQ(box.offset, 2.5);
}

TEST(LeesEdwardsBox, CrossingTopShiftsXByMinusOffset) {
  LeesEdwardsBox box(10.0, 0.37);  // offset 3.7
  double x = 5.0, y = 10.2;
  box.wrap(x, y);
  EXPECT_NEAR(y, 0.2, 1e-12);
  EXPECT_NEAR(x, 1.3, 1e-12);
  x = 1.0, y = -0.5;  // bottom: +offset
  box.wrap(x, y);
  EXPECT_NEAR(y, 9.5, 1e-12);
  EXPECT_NEAR(x, 4.7, 1e-12);
}

TEST(LeesEdwardsBox, WrapHandlesSeveralBoxLengthsAndNonFinite) {
  LeesEdwardsBox box(10.0, 0.37);
  double x = 5.0, y = 31.0;  // three crossings upwards
  box.wrap(x, y);
  EXPECT_NEAR(y, 1.0, 1e-12);
  EXPECT_NEAR(x, 5.0 - 3 * 3.7 + 10.0, 1e-12);
  double xi = INFINITY, yi = 1.0;
  box.wrap(xi, yi);  // must return, not loop
  EXPECT_TRUE(std::isinf(xi));
}

TEST(LeesEdwardsBox, MinimumImageIsAntisymmetricAcrossTheSeam) {
  LeesEdwardsBox box(10.0, 12.9);
  // i near the top, j near the bottom: the image of j above the top is shifted by +offset.
  const double xi = 2.0, yi = 9.8, xj = 1.2, yj = 0.3;
  double dx = xi - xj, dy = yi - yj;
  box.minimum_image(dx, dy);
  EXPECT_NEAR(dy, -0.5, 1e-12);
  double expect_dx = xi - (xj + 9.0);
  expect_dx -= 10.0 * std::round(expect_dx / 10.0);
  EXPECT_NEAR(dx, expect_dx, 1e-12);
  double rx = xj - xi, ry = yj - yi;
  box.minimum_image(rx, ry);
  EXPECT_EQ(rx, -dx);  // bitwise
  EXPECT_EQ(ry, -dy);
}
