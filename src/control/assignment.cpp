#include "control/assignment.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace troupe::control {
namespace {

// The Hungarian method with row and column potentials (O(n^3)) on a square cost matrix; returns the
// column assigned to each row.
std::vector<int> minimum_cost_assignment(const std::vector<std::vector<double>>& cost) {
  const size_t n = cost.size();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> row_potential(n + 1, 0), column_potential(n + 1, 0);
  std::vector<size_t> row_of_column(n + 1, 0), previous(n + 1, 0);  // 1-based; column 0 is a sentinel
  for (size_t row = 1; row <= n; ++row) {
    row_of_column[0] = row;
    size_t column = 0;
    std::vector<double> slack(n + 1, inf);
    std::vector<bool> used(n + 1, false);
    do {  // grow a tree of tight edges until it reaches a free column
      used[column] = true;
      const size_t r = row_of_column[column];
      double delta = inf;
      size_t next = 0;
      for (size_t c = 1; c <= n; ++c) {
        if (used[c]) continue;
        const double reduced = cost[r - 1][c - 1] - row_potential[r] - column_potential[c];
        if (reduced < slack[c]) {
          slack[c] = reduced;
          previous[c] = column;
        }
        if (slack[c] < delta) {
          delta = slack[c];
          next = c;
        }
      }
      for (size_t c = 0; c <= n; ++c) {
        if (used[c]) {
          row_potential[row_of_column[c]] += delta;
          column_potential[c] -= delta;
        } else {
          slack[c] -= delta;
        }
      }
      column = next;
    } while (row_of_column[column] != 0);
    do {  // flip the augmenting path
      const size_t before = previous[column];
      row_of_column[column] = row_of_column[before];
      column = before;
    } while (column != 0);
  }
  std::vector<int> column_of_row(n);
  for (size_t c = 1; c <= n; ++c) column_of_row[row_of_column[c] - 1] = static_cast<int>(c - 1);
  return column_of_row;
}

}  // namespace

std::vector<int> assign_slots(const Formation& from, const Formation& to) {
  if (from.size() != to.size()) {
    throw Error("assign_slots: " + std::to_string(from.size()) + " dancers for " + std::to_string(to.size()) +
                " slots");
  }
  std::vector<std::vector<double>> cost(from.size(), std::vector<double>(to.size()));
  for (size_t i = 0; i < from.size(); ++i) {
    for (size_t j = 0; j < to.size(); ++j) cost[i][j] = std::pow(distance(from[i], to[j]), 2);
  }
  return minimum_cost_assignment(cost);
}

}  // namespace troupe::control
