#include "stringnet/teams.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

#include "stringnet/assignment.hpp"
#include "stringnet/validate.hpp"

namespace stringnet {
namespace {

void check_needed(const std::vector<int>& needed, const char* who) {
  for (std::size_t k = 0; k < needed.size(); ++k)
    if (needed[k] < 1)
      throw ParameterError(std::string(who) + ": needed[" + std::to_string(k) + "] = " + std::to_string(needed[k]) +
                           ": must be >= 1 (a team has at least one defender)");
}

void check_points(const Points& p, const char* field) {
  if (!p.allFinite()) throw ParameterError(std::string(field) + ": every coordinate must be finite");
}

}  // namespace

int spare_seats(int spare, int needed, int total_need) {
  return total_need > 0 ? (spare * needed + total_need - 1) / total_need : 0;
}

TeamPlan assign_teams(const Eigen::MatrixXd& travel, const std::vector<int>& needed,
                      const std::vector<int>& priority) {
  const int n = static_cast<int>(travel.rows()), swarms = static_cast<int>(needed.size());
  if (travel.cols() != swarms)
    throw ParameterError("assign_teams: travel has " + std::to_string(travel.cols()) + " columns for " +
                         std::to_string(swarms) + " swarms: must be one column per swarm");
  if (!travel.allFinite() || (travel.size() > 0 && travel.minCoeff() < 0))
    throw ParameterError("assign_teams: travel: every cost must be finite and >= 0");
  check_needed(needed, "assign_teams");
  std::vector<int> seen(swarms, 0);
  for (int k : priority) {
    if (k < 0 || k >= swarms || seen[k]++)
      throw ParameterError("assign_teams: priority = " + std::to_string(k) + ": must list every swarm index " +
                           "0.." + std::to_string(swarms - 1) + " once");
  }
  if (static_cast<int>(priority.size()) != swarms)
    throw ParameterError("assign_teams: priority lists " + std::to_string(priority.size()) + " swarms of " +
                         std::to_string(swarms) + ": must list every swarm once");

  TeamPlan plan;
  plan.team_of.assign(n, -1);
  int free = n;
  for (int k : priority) {
    if (needed[k] <= free) {
      plan.served.push_back(k);
      free -= needed[k];
    } else {
      plan.left.push_back(k);
      plan.left_why.push_back("swarm " + std::to_string(k) + " needs " + std::to_string(needed[k]) +
                              " defenders, only " + std::to_string(free) + " left after the swarms served before it");
    }
  }
  if (plan.served.empty()) return plan;

  // One column per required seat and each served swarm's share of the spare seats; the
  // spare seats nobody takes go to dummy rows, which may not sit in a required seat (cost
  // `barred`, more than any assignment of real defenders costs).
  const int spare = free;
  int total_need = 0;
  for (int k : plan.served) total_need += needed[k];
  std::vector<int> column_swarm, column_required;
  for (int k : plan.served) {
    for (int s = 0; s < needed[k]; ++s) column_swarm.push_back(k), column_required.push_back(1);
    for (int s = 0; s < spare_seats(spare, needed[k], total_need); ++s) column_swarm.push_back(k), column_required.push_back(0);
  }
  const int columns = static_cast<int>(column_swarm.size());  // n and the shares' rounding up
  const double barred = (n + 1) * (travel.size() > 0 ? travel.maxCoeff() + 1.0 : 1.0);
  Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(columns, columns);
  for (int c = 0; c < columns; ++c) {
    for (int j = 0; j < n; ++j) cost(j, c) = travel(j, column_swarm[c]);
    for (int j = n; j < columns; ++j) cost(j, c) = column_required[c] ? barred : 0.0;
  }
  const std::vector<int> seat = min_cost_assignment(cost);
  for (int j = 0; j < n; ++j) {
    plan.team_of[j] = column_swarm[seat[j]];
    plan.cost += travel(j, plan.team_of[j]);
  }
  return plan;
}

LineSplit split_line(const Points& line, const Points& centres, const std::vector<int>& needed, int exact_limit) {
  const int n = static_cast<int>(line.rows()), m = static_cast<int>(centres.rows());
  if (n < 1) throw ParameterError("split_line: line: must hold at least one defender");
  if (m < 1) throw ParameterError("split_line: centres: must hold at least one child swarm");
  if (static_cast<int>(needed.size()) != m)
    throw ParameterError("split_line: needed has " + std::to_string(needed.size()) + " entries for " +
                         std::to_string(m) + " children: must be one per child");
  if (exact_limit < 0) throw ParameterError("split_line: exact_limit = " + std::to_string(exact_limit) + ": must be >= 0");
  check_points(line, "split_line: line");
  check_points(centres, "split_line: centres");
  check_needed(needed, "split_line");
  const int total = std::accumulate(needed.begin(), needed.end(), 0);
  if (total > n)
    throw ParameterError("split_line: the children need " + std::to_string(total) + " defenders: the line has " +
                         std::to_string(n));

  // prefix[c][t]: the summed distance of the line's first t defenders to child c's centre.
  std::vector<std::vector<double>> prefix(m, std::vector<double>(n + 1, 0.0));
  for (int c = 0; c < m; ++c)
    for (int t = 0; t < n; ++t) prefix[c][t + 1] = prefix[c][t] + (line.row(t) - centres.row(c)).norm();

  const double inf = std::numeric_limits<double>::infinity();
  // The best sizes for one order: f[i][j], the first j defenders given to the first i
  // children of the order; from[i][j], where child i's piece starts.
  std::vector<std::vector<double>> f(m + 1, std::vector<double>(n + 1));
  std::vector<std::vector<int>> from(m + 1, std::vector<int>(n + 1, -1));
  auto solve = [&](const std::vector<int>& order) {
    for (auto& row : f) std::fill(row.begin(), row.end(), inf);
    f[0][0] = 0.0;
    for (int i = 1; i <= m; ++i) {
      const int c = order[i - 1];
      for (int j = needed[c]; j <= n; ++j) {
        for (int start = 0; start + needed[c] <= j; ++start) {
          if (f[i - 1][start] == inf) continue;
          const double value = f[i - 1][start] + prefix[c][j] - prefix[c][start];
          if (value < f[i][j]) f[i][j] = value, from[i][j] = start;
        }
      }
    }
    return f[m][n];
  };
  auto read_back = [&](const std::vector<int>& order, LineSplit& split) {
    split.team_of.assign(n, -1);
    for (int i = m, j = n; i > 0; --i) {
      const int start = from[i][j];
      for (int t = start; t < j; ++t) split.team_of[t] = order[i - 1];
      j = start;
    }
  };

  LineSplit best;
  best.cost = inf;
  std::vector<int> order(m);
  std::iota(order.begin(), order.end(), 0);
  if (m <= exact_limit) {
    do {
      const double value = solve(order);
      if (value < best.cost) best.cost = value, best.order = order, read_back(order, best);
    } while (std::next_permutation(order.begin(), order.end()));
  } else {
    // The order of the centres along the line (first defender to last); ties by index.
    const Vec2 along = line.row(n - 1) - line.row(0);
    std::vector<double> key(m);
    for (int c = 0; c < m; ++c) key[c] = Vec2(centres.row(c)).dot(along);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
    best.cost = solve(order);
    best.order = order;
    best.exact = false;
    read_back(order, best);
  }
  return best;
}

}  // namespace stringnet
