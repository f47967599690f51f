// Matrix assertions for the gtest files.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>

#define EXPECT_EIGEN_NEAR(a, b, tol)                                                    \
  EXPECT_TRUE(((a) - (b)).cwiseAbs().maxCoeff() <= (tol))                               \
      << "expected\n" << (b) << "\ngot\n" << (a) << "\nmax |diff| "                     \
      << ((a) - (b)).cwiseAbs().maxCoeff() << " > " << (tol)
