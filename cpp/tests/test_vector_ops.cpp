#include <gtest/gtest.h>

#include <cmath>

#include "eigen_testing.hpp"
#include "stringnet/vector_ops.hpp"

using namespace stringnet;

TEST(Sig, NormIsRaisedToAlphaAndDirectionKept) {
  const Vec2 x(3.0, -4.0);  // norm 5
  for (double alpha : {0.3, 0.818, 0.9, 1.0, 2.0}) {
    const Vec2 s = sig(x, alpha);
    EXPECT_NEAR(s.norm(), std::pow(5.0, alpha), 1e-12);
    EXPECT_NEAR(s.normalized().dot(x.normalized()), 1.0, 1e-15);
  }
  EXPECT_EIGEN_NEAR(sig(x, 1.0), x, 0.0);
}

TEST(Sig, IsZeroAndContinuousAtTheOrigin) {
  for (double alpha : {0.1, 0.5, 0.9, 1.5}) {
    EXPECT_EIGEN_NEAR(sig(Vec2::Zero(), alpha), Vec2::Zero(), 0.0);
    EXPECT_LT(sig(Vec2(1e-12, 0.0), alpha).norm(), std::pow(1e-12, alpha) * (1 + 1e-12));
    EXPECT_TRUE(sig(Vec2(1e-300, 1e-300), alpha).allFinite());
  }
}

TEST(Saturate, ClampsTheNormOnlyAboveTheLimit) {
  EXPECT_EIGEN_NEAR(saturate(Vec2(3.0, 4.0), 10.0), Vec2(3.0, 4.0), 0.0);
  EXPECT_EIGEN_NEAR(saturate(Vec2(3.0, 4.0), 5.0), Vec2(3.0, 4.0), 0.0);
  EXPECT_EIGEN_NEAR(saturate(Vec2(30.0, 40.0), 5.0), Vec2(3.0, 4.0), 1e-14);
  EXPECT_EIGEN_NEAR(saturate(Vec2::Zero(), 5.0), Vec2::Zero(), 0.0);
  EXPECT_EIGEN_NEAR(saturate(Vec2::Zero(), 0.0), Vec2::Zero(), 0.0);
  EXPECT_EIGEN_NEAR(saturate(Vec2(1.0, 1.0), 0.0), Vec2::Zero(), 0.0);
}
