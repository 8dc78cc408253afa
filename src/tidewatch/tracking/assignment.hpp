#pragma once
// Assignment of rows (tracked objects) to columns (detections) behind one small interface, so the
// optimal solver of the paper (Munkres / Hungarian method, section 3.3) and a greedy matcher can be
// swapped for comparison.
//
// Problem solved by every solver: pick a one-to-one set of allowed (row, col) pairs. A pair is
// forbidden when its cost is +infinity (CostMatrix::kForbidden). The optimal solver returns, among
// the matchings with the largest possible number of pairs, one with the smallest total cost. This
// is what "gated Hungarian assignment" means in trackers: rows or columns left over stay unassigned.
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace tidewatch::tracking {

/// Dense rows x cols cost matrix, row-major. Entries must be finite or +infinity (forbidden).
class CostMatrix {
 public:
  static constexpr double kForbidden = std::numeric_limits<double>::infinity();

  CostMatrix() = default;
  CostMatrix(int rows, int cols, double fill = kForbidden);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  double operator()(int r, int c) const { return data_[static_cast<std::size_t>(r) * cols_ + c]; }
  double& operator()(int r, int c) { return data_[static_cast<std::size_t>(r) * cols_ + c]; }
  bool allowed(int r, int c) const { return (*this)(r, c) != kForbidden; }
  void forbid(int r, int c) { (*this)(r, c) = kForbidden; }
  const std::vector<double>& data() const { return data_; }

  /// Throws std::invalid_argument naming the first entry that is NaN or -infinity.
  void validate() const;

 private:
  int rows_ = 0;
  int cols_ = 0;
  std::vector<double> data_;
};

struct AssignmentResult {
  std::vector<int> col_for_row;  ///< per row: assigned column or -1
  std::vector<int> row_for_col;  ///< per column: assigned row or -1
  double total_cost = 0.0;       ///< sum of the costs of the assigned pairs
  int assigned = 0;              ///< number of assigned pairs
  int components = 0;            ///< diagnostics: independent sub-problems solved (optimal solver)
};

class AssignmentSolver {
 public:
  virtual ~AssignmentSolver() = default;
  /// Throws std::invalid_argument for a matrix with NaN or -infinity entries.
  virtual AssignmentResult solve(const CostMatrix& costs) const = 0;
  virtual std::string name() const = 0;
};

/// Optimal: shortest augmenting path form of the Hungarian method (Jonker-Volgenant style,
/// O(n^2 m) for n <= m), with a row-minimum start and a split of the allowed-pair graph into
/// connected components that are solved independently (exact; makes sparse tracking problems cheap).
class HungarianSolver final : public AssignmentSolver {
 public:
  AssignmentResult solve(const CostMatrix& costs) const override;
  std::string name() const override { return "hungarian"; }
};

/// Greedy: repeatedly takes the cheapest remaining allowed pair (ties by row, then column).
/// Never better than the optimal solver; for comparison only.
class GreedySolver final : public AssignmentSolver {
 public:
  AssignmentResult solve(const CostMatrix& costs) const override;
  std::string name() const override { return "greedy"; }
};

/// "hungarian" or "greedy"; throws std::invalid_argument otherwise.
std::unique_ptr<AssignmentSolver> make_assignment_solver(const std::string& name);

}  // namespace tidewatch::tracking
