// Assignment solvers against an exhaustive reference on small random matrices.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "tidewatch/tracking/assignment.hpp"

namespace tidewatch::tracking {
namespace {

/// Best matching by brute force: every partial injection rows -> allowed columns; best = most
/// pairs, then least cost.
struct Best {
  int count = -1;
  double cost = 0.0;
};

void enumerate(const CostMatrix& c, int row, std::vector<char>& col_used, int count, double cost, Best& best) {
  if (row == c.rows()) {
    if (count > best.count || (count == best.count && cost < best.cost)) {
      best.count = count;
      best.cost = cost;
    }
    return;
  }
  enumerate(c, row + 1, col_used, count, cost, best);  // row left unassigned
  for (int j = 0; j < c.cols(); ++j) {
    if (col_used[static_cast<std::size_t>(j)] || !c.allowed(row, j)) continue;
    col_used[static_cast<std::size_t>(j)] = 1;
    enumerate(c, row + 1, col_used, count + 1, cost + c(row, j), best);
    col_used[static_cast<std::size_t>(j)] = 0;
  }
}

Best brute_force(const CostMatrix& c) {
  Best best;
  std::vector<char> used(static_cast<std::size_t>(c.cols()), 0);
  enumerate(c, 0, used, 0, 0.0, best);
  return best;
}

/// The result is a valid matching over allowed pairs and its totals add up.
void expect_consistent(const CostMatrix& c, const AssignmentResult& r) {
  ASSERT_EQ(r.col_for_row.size(), static_cast<std::size_t>(c.rows()));
  ASSERT_EQ(r.row_for_col.size(), static_cast<std::size_t>(c.cols()));
  int count = 0;
  double cost = 0.0;
  for (int i = 0; i < c.rows(); ++i) {
    const int j = r.col_for_row[static_cast<std::size_t>(i)];
    if (j < 0) continue;
    ASSERT_LT(j, c.cols());
    EXPECT_TRUE(c.allowed(i, j)) << "row " << i << " assigned to forbidden column " << j;
    EXPECT_EQ(r.row_for_col[static_cast<std::size_t>(j)], i);
    ++count;
    cost += c(i, j);
  }
  for (int j = 0; j < c.cols(); ++j) {
    const int i = r.row_for_col[static_cast<std::size_t>(j)];
    if (i >= 0) {
      EXPECT_EQ(r.col_for_row[static_cast<std::size_t>(i)], j);
    }
  }
  EXPECT_EQ(count, r.assigned);
  EXPECT_NEAR(cost, r.total_cost, 1e-9 * (1.0 + std::abs(cost)));
}

enum class CostKind { Uniform, SmallIntegers, Negative, Large };

CostMatrix random_matrix(int rows, int cols, double forbidden_fraction, CostKind kind, std::mt19937& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_int_distribution<int> small(0, 3);
  CostMatrix c(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      double v = 0.0;
      switch (kind) {
        case CostKind::Uniform: v = u01(rng); break;
        case CostKind::SmallIntegers: v = small(rng); break;  // many ties
        case CostKind::Negative: v = -5.0 + 10.0 * u01(rng); break;
        case CostKind::Large: v = 1e6 * u01(rng); break;
      }
      const bool forbid = u01(rng) < forbidden_fraction;
      c(i, j) = forbid ? CostMatrix::kForbidden : v;
    }
  }
  return c;
}

struct GridCase {
  double forbidden_fraction;
  CostKind kind;
};

class AssignmentVsBruteForce : public ::testing::TestWithParam<GridCase> {};

TEST_P(AssignmentVsBruteForce, HungarianIsOptimalAndGreedyNeverBetter) {
  const GridCase g = GetParam();
  std::mt19937 rng(1234u + static_cast<unsigned>(g.forbidden_fraction * 100) + 7u * static_cast<unsigned>(g.kind));
  HungarianSolver hungarian;
  GreedySolver greedy;
  int checked = 0;
  for (int rows = 1; rows <= 8; ++rows) {
    for (int cols = 1; cols <= 8; ++cols) {
      const int trials = (rows * cols >= 49) ? 2 : 6;
      for (int t = 0; t < trials; ++t) {
        const CostMatrix c = random_matrix(rows, cols, g.forbidden_fraction, g.kind, rng);
        const Best best = brute_force(c);
        const AssignmentResult h = hungarian.solve(c);
        expect_consistent(c, h);
        const double tol = 1e-9 * (1.0 + std::abs(best.cost));
        ASSERT_EQ(h.assigned, best.count) << rows << "x" << cols << " trial " << t;
        ASSERT_NEAR(h.total_cost, best.cost, tol) << rows << "x" << cols << " trial " << t;

        const AssignmentResult gr = greedy.solve(c);
        expect_consistent(c, gr);
        const bool greedy_better =
            gr.assigned > best.count || (gr.assigned == best.count && gr.total_cost < best.cost - tol);
        EXPECT_FALSE(greedy_better) << rows << "x" << cols << " trial " << t;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 300);
}

INSTANTIATE_TEST_SUITE_P(Grid, AssignmentVsBruteForce,
                         ::testing::Values(GridCase{0.0, CostKind::Uniform}, GridCase{0.3, CostKind::Uniform},
                                           GridCase{0.7, CostKind::Uniform}, GridCase{0.0, CostKind::SmallIntegers},
                                           GridCase{0.4, CostKind::SmallIntegers}, GridCase{0.3, CostKind::Negative},
                                           GridCase{0.2, CostKind::Large}));

TEST(Assignment, GreedyIsWorseOnAKnownCase) {
  // Greedy takes (0,0)=1 first and is left with (1,1)=10; the optimum is 2 + 2.
  CostMatrix c(2, 2);
  c(0, 0) = 1.0;
  c(0, 1) = 2.0;
  c(1, 0) = 2.0;
  c(1, 1) = 10.0;
  EXPECT_DOUBLE_EQ(HungarianSolver().solve(c).total_cost, 4.0);
  EXPECT_DOUBLE_EQ(GreedySolver().solve(c).total_cost, 11.0);
}

TEST(Assignment, CardinalityBeatsCost) {
  // Taking the cheap (0,0) pair would leave row 1 without an allowed column.
  CostMatrix c(2, 2);
  c(0, 0) = 0.1;
  c(0, 1) = 5.0;
  c(1, 0) = 5.0;
  const AssignmentResult r = HungarianSolver().solve(c);
  EXPECT_EQ(r.assigned, 2);
  EXPECT_EQ(r.col_for_row[0], 1);
  EXPECT_EQ(r.col_for_row[1], 0);
}

TEST(Assignment, EmptyAndAllForbidden) {
  for (const auto& c : {CostMatrix(0, 5), CostMatrix(4, 0), CostMatrix(0, 0), CostMatrix(3, 3)}) {
    const AssignmentResult h = HungarianSolver().solve(c);
    EXPECT_EQ(h.assigned, 0);
    EXPECT_EQ(h.col_for_row.size(), static_cast<std::size_t>(c.rows()));
    EXPECT_EQ(h.row_for_col.size(), static_cast<std::size_t>(c.cols()));
    for (int j : h.col_for_row) EXPECT_EQ(j, -1);
    EXPECT_EQ(GreedySolver().solve(c).assigned, 0);
  }
}

TEST(Assignment, IndependentComponentsAreSolvedSeparately) {
  CostMatrix c(4, 4);
  c(0, 0) = 1.0;
  c(1, 1) = 1.0;
  c(2, 2) = 1.0;
  c(2, 3) = 0.5;
  c(3, 2) = 0.5;
  const AssignmentResult r = HungarianSolver().solve(c);
  EXPECT_EQ(r.components, 3);
  EXPECT_EQ(r.assigned, 4);
  EXPECT_DOUBLE_EQ(r.total_cost, 3.0);
}

TEST(Assignment, RejectsNanAndMinusInfinity) {
  CostMatrix c(2, 2, 1.0);
  c(1, 0) = std::nan("");
  EXPECT_THROW(HungarianSolver().solve(c), std::invalid_argument);
  EXPECT_THROW(GreedySolver().solve(c), std::invalid_argument);
  c(1, 0) = -std::numeric_limits<double>::infinity();
  EXPECT_THROW(HungarianSolver().solve(c), std::invalid_argument);
  EXPECT_THROW(CostMatrix(-1, 2), std::invalid_argument);
  EXPECT_THROW(make_assignment_solver("auction"), std::invalid_argument);
  EXPECT_EQ(make_assignment_solver("greedy")->name(), "greedy");
}

TEST(Assignment, LargeRandomMatchesGreedyLowerBoundAndIsConsistent) {
  // 200 x 300 dense: no brute force possible; check consistency, full cardinality, and that no
  // single pairwise swap improves the result (a necessary optimality condition).
  std::mt19937 rng(99);
  const CostMatrix c = random_matrix(200, 300, 0.0, CostKind::Uniform, rng);
  const AssignmentResult r = HungarianSolver().solve(c);
  expect_consistent(c, r);
  EXPECT_EQ(r.assigned, 200);
  EXPECT_LE(r.total_cost, GreedySolver().solve(c).total_cost);
  for (int a = 0; a < 200; ++a) {
    for (int b = a + 1; b < 200; ++b) {
      const int ja = r.col_for_row[static_cast<std::size_t>(a)];
      const int jb = r.col_for_row[static_cast<std::size_t>(b)];
      ASSERT_LE(c(a, ja) + c(b, jb), c(a, jb) + c(b, ja) + 1e-12);
    }
    // Moving a row to an unused column never helps either.
    for (int j = 0; j < 300; ++j) {
      if (r.row_for_col[static_cast<std::size_t>(j)] < 0) {
        ASSERT_LE(c(a, r.col_for_row[static_cast<std::size_t>(a)]), c(a, j) + 1e-12);
      }
    }
  }
}


TEST(Assignment, SquareStartAgreesWithRectangularPathOnLargeMatrices) {
  // Square matrices take the Jonker-Volgenant start; adding one column of very expensive costs makes
  // the same problem rectangular (row-minimum start). Both optima must cost the same.
  std::mt19937 rng(2024);
  for (CostKind kind : {CostKind::Uniform, CostKind::SmallIntegers, CostKind::Negative}) {
    for (int n : {30, 150}) {
      const CostMatrix sq = random_matrix(n, n, 0.0, kind, rng);
      CostMatrix wide(n, n + 1);
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) wide(i, j) = sq(i, j);
        wide(i, n) = 1e7;
      }
      const AssignmentResult a = HungarianSolver().solve(sq);
      const AssignmentResult b = HungarianSolver().solve(wide);
      expect_consistent(sq, a);
      EXPECT_EQ(a.assigned, n);
      EXPECT_EQ(b.row_for_col[static_cast<std::size_t>(n)], -1);
      EXPECT_NEAR(a.total_cost, b.total_cost, 1e-9 * (1.0 + std::abs(a.total_cost)));
    }
  }
}

}  // namespace
}  // namespace tidewatch::tracking
