#include <gtest/gtest.h>

#include <cmath>

#include "stringnet/blend.hpp"
#include "stringnet/validate.hpp"

using namespace stringnet;

namespace {
const Doublet kDoublets[] = {{19.0, 22.5}, {0.0, 1.0}, {61.0, 66.0}, {2.2, 18.2}};
}

TEST(Blend, OneBelowAndZeroAboveTheDoublet) {
  for (const auto& d : kDoublets) {
    for (double x : {d.lo - 100.0, d.lo - 1e-9, d.lo}) EXPECT_EQ(blend(d, x), 1.0);
    for (double x : {d.hi, d.hi + 1e-9, d.hi + 1e6}) EXPECT_EQ(blend(d, x), 0.0);
    EXPECT_EQ(blend_derivative(d, d.lo - 1.0), 0.0);
    EXPECT_EQ(blend_derivative(d, d.hi + 1.0), 0.0);
  }
}

TEST(Blend, MatchesThePapersCubicCoefficients) {
  for (const auto& d : kDoublets) {
    const auto [A, B, C, D] = blend_coefficients(d);
    for (int k = 0; k <= 100; ++k) {
      const double x = d.lo + (d.hi - d.lo) * k / 100.0;
      EXPECT_NEAR(blend(d, x), ((A * x + B) * x + C) * x + D, 1e-9);
      EXPECT_NEAR(blend_derivative(d, x), (3.0 * A * x + 2.0 * B) * x + C, 1e-9);
    }
  }
}

TEST(Blend, IsContinuouslyDifferentiableAtBothEnds) {
  for (const auto& d : kDoublets) {
    const double h = 1e-7 * (d.hi - d.lo);
    for (double end : {d.lo, d.hi}) {
      const double left = (blend(d, end) - blend(d, end - h)) / h;
      const double right = (blend(d, end + h) - blend(d, end)) / h;
      EXPECT_NEAR(left, right, 1e-6) << "at " << end;
      EXPECT_NEAR(left, 0.0, 1e-6);
      EXPECT_NEAR(blend(d, end - h), blend(d, end + h), 1e-6);
    }
  }
}

TEST(Blend, DerivativeMatchesFiniteDifferencesAndDecreases) {
  for (const auto& d : kDoublets) {
    const double h = 1e-6 * (d.hi - d.lo);
    for (int k = 1; k < 50; ++k) {
      const double x = d.lo + (d.hi - d.lo) * k / 50.0;
      const double fd = (blend(d, x + h) - blend(d, x - h)) / (2 * h);
      EXPECT_NEAR(blend_derivative(d, x), fd, 1e-6 * std::max(1.0, std::abs(fd)));
      EXPECT_LT(blend_derivative(d, x), 0.0);
    }
    EXPECT_NEAR(blend(d, 0.5 * (d.lo + d.hi)), 0.5, 1e-12);
  }
}

TEST(Blend, ValidateNamesTheField) {
  EXPECT_THROW((Doublet{2.0, 1.0}.validate()), ParameterError);
  EXPECT_THROW((Doublet{1.0, 1.0}.validate()), ParameterError);
  EXPECT_THROW((Doublet{-1.0, 1.0}.validate()), ParameterError);
  EXPECT_THROW((Doublet{0.0, NAN}.validate()), ParameterError);
  try {
    Doublet{3.0, 2.0}.validate("attackers.defender.blend");
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("attackers.defender.blend.hi"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("greater than"), std::string::npos) << e.what();
  }
}
