// Minimum-cost assignment (the Hungarian method), used to give each defender a
// gathering slot by least total travel distance rather than by index.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace stringnet {

// For a square cost matrix, the column assigned to each row minimising the total
// cost (Kuhn-Munkres with potentials, O(n^3)). Ties are broken deterministically.
std::vector<int> min_cost_assignment(const Eigen::MatrixXd& cost);

}  // namespace stringnet
