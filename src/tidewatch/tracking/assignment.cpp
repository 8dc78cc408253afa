#include "tidewatch/tracking/assignment.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <tuple>

namespace tidewatch::tracking {

CostMatrix::CostMatrix(int rows, int cols, double fill) : rows_(rows), cols_(cols) {
  if (rows < 0 || cols < 0) {
    throw std::invalid_argument("CostMatrix: negative size " + std::to_string(rows) + " x " + std::to_string(cols));
  }
  data_.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), fill);
}

void CostMatrix::validate() const {
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      const double v = (*this)(r, c);
      if (std::isnan(v) || v == -std::numeric_limits<double>::infinity()) {
        throw std::invalid_argument("CostMatrix: entry (" + std::to_string(r) + ", " + std::to_string(c) +
                                    ") is " + (std::isnan(v) ? "NaN" : "-inf") +
                                    "; expected a finite cost or +inf (forbidden)");
      }
    }
  }
}

namespace {

AssignmentResult empty_result(int rows, int cols) {
  AssignmentResult r;
  r.col_for_row.assign(static_cast<std::size_t>(rows), -1);
  r.row_for_col.assign(static_cast<std::size_t>(cols), -1);
  return r;
}

/// Square start of Jonker & Volgenant (1987): column reduction, reduction transfer and two rounds of
/// augmenting row reduction. Leaves every assigned row on a column of minimal c_ij - v_j, and sets
/// u_i to that minimum for every row, so all reduced costs are >= 0 and 0 on the partial matching.
void jonker_volgenant_start(const std::vector<double>& c, int n, std::vector<double>& u, std::vector<double>& v,
                            std::vector<int>& col4row, std::vector<int>& row4col) {
  const auto at = [&](int i, int j) { return c[static_cast<std::size_t>(i) * n + j]; };
  const auto sz = [](int k) { return static_cast<std::size_t>(k); };
  std::vector<int> matches(sz(n), 0);
  // Column reduction: v_j = column minimum; its row takes the column (keeping the smallest v on collisions).
  for (int j = n - 1; j >= 0; --j) {
    int imin = 0;
    double vmin = at(0, j);
    for (int i = 1; i < n; ++i) {
      if (at(i, j) < vmin) {
        vmin = at(i, j);
        imin = i;
      }
    }
    v[sz(j)] = vmin;
    if (++matches[sz(imin)] == 1) {
      col4row[sz(imin)] = j;
      row4col[sz(j)] = imin;
    } else if (v[sz(j)] < v[sz(col4row[sz(imin)])]) {
      const int j1 = col4row[sz(imin)];
      col4row[sz(imin)] = j;
      row4col[sz(j)] = imin;
      row4col[sz(j1)] = -1;
    } else {
      row4col[sz(j)] = -1;
    }
  }
  // Reduction transfer for rows that got exactly one column; collect the free rows.
  std::vector<int> free_rows;
  for (int i = 0; i < n; ++i) {
    if (matches[sz(i)] == 0) {
      free_rows.push_back(i);
    } else if (matches[sz(i)] == 1) {
      const int j1 = col4row[sz(i)];
      double mn = std::numeric_limits<double>::infinity();
      for (int j = 0; j < n; ++j) {
        if (j != j1) mn = std::min(mn, at(i, j) - v[sz(j)]);
      }
      if (std::isfinite(mn)) v[sz(j1)] -= mn;
    }
  }
  // Augmenting row reduction, twice.
  for (int round = 0; round < 2 && n > 1; ++round) {
    std::size_t k = 0;
    const std::size_t previous = free_rows.size();
    std::vector<int> next_free;
    while (k < previous) {
      const int i = free_rows[k++];
      double umin = at(i, 0) - v[0];
      double usubmin = std::numeric_limits<double>::infinity();
      int j1 = 0;
      int j2 = -1;
      for (int j = 1; j < n; ++j) {
        const double h = at(i, j) - v[sz(j)];
        if (h < usubmin) {
          if (h >= umin) {
            usubmin = h;
            j2 = j;
          } else {
            usubmin = umin;
            umin = h;
            j2 = j1;
            j1 = j;
          }
        }
      }
      int i0 = row4col[sz(j1)];
      const bool strictly = umin < usubmin;
      if (strictly) {
        v[sz(j1)] -= usubmin - umin;
      } else if (i0 >= 0) {
        j1 = j2;
        i0 = row4col[sz(j2)];
      }
      if (col4row[sz(i)] >= 0) row4col[sz(col4row[sz(i)])] = -1;  // (free rows own no column)
      col4row[sz(i)] = j1;
      row4col[sz(j1)] = i;
      if (i0 >= 0) {
        col4row[sz(i0)] = -1;
        if (strictly) {
          free_rows[--k] = i0;  // continue the augmenting path with the displaced row
        } else {
          next_free.push_back(i0);
        }
      }
    }
    free_rows = std::move(next_free);
  }
  // Row potentials: the minimum reduced cost of each row (that of its column when assigned).
  for (int i = 0; i < n; ++i) {
    if (col4row[sz(i)] >= 0) {
      u[sz(i)] = at(i, col4row[sz(i)]) - v[sz(col4row[sz(i)])];
    } else {
      double mn = std::numeric_limits<double>::infinity();
      for (int j = 0; j < n; ++j) mn = std::min(mn, at(i, j) - v[sz(j)]);
      u[sz(i)] = mn;
    }
  }
}

/// Dense rectangular problem with n <= m, all entries finite, row-major `c`. Returns the column of
/// each row (every row is assigned). Shortest augmenting paths with Dijkstra over the reduced costs.
std::vector<int> solve_dense(const std::vector<double>& c, int n, int m) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<std::size_t>(n), 0.0), v(static_cast<std::size_t>(m), 0.0);
  std::vector<int> col4row(static_cast<std::size_t>(n), -1), row4col(static_cast<std::size_t>(m), -1);

  if (n == m) {
    jonker_volgenant_start(c, n, u, v, col4row, row4col);
  } else {
    // Rectangular: u_i = row minimum, v = 0 keeps every reduced cost >= 0 (and v <= 0, which the
    // rectangular dual needs for the columns left unassigned); rows whose minimum column is still
    // free take it (reduced cost 0, consistent with complementary slackness).
    for (int i = 0; i < n; ++i) {
      const double* row = &c[static_cast<std::size_t>(i) * m];
      int best = 0;
      for (int j = 1; j < m; ++j) {
        if (row[j] < row[best]) best = j;
      }
      u[static_cast<std::size_t>(i)] = row[best];
      if (row4col[static_cast<std::size_t>(best)] < 0) {
        row4col[static_cast<std::size_t>(best)] = i;
        col4row[static_cast<std::size_t>(i)] = best;
      }
    }
  }

  std::vector<double> dist(static_cast<std::size_t>(m));
  std::vector<int> path(static_cast<std::size_t>(m));
  std::vector<int> remaining(static_cast<std::size_t>(m));
  std::vector<char> scanned_row(static_cast<std::size_t>(n));
  std::vector<char> scanned_col(static_cast<std::size_t>(m));

  for (int cur = 0; cur < n; ++cur) {
    if (col4row[static_cast<std::size_t>(cur)] >= 0) continue;
    std::fill(dist.begin(), dist.end(), inf);
    std::fill(scanned_row.begin(), scanned_row.end(), 0);
    std::fill(scanned_col.begin(), scanned_col.end(), 0);
    std::iota(remaining.begin(), remaining.end(), 0);
    int n_remaining = m;
    double min_val = 0.0;
    int i = cur;
    int sink = -1;
    while (sink < 0) {
      scanned_row[static_cast<std::size_t>(i)] = 1;
      const double* row = &c[static_cast<std::size_t>(i) * m];
      const double ui = u[static_cast<std::size_t>(i)];
      int best_index = -1;
      double lowest = inf;
      for (int k = 0; k < n_remaining; ++k) {
        const int j = remaining[static_cast<std::size_t>(k)];
        const double r = min_val + row[j] - ui - v[static_cast<std::size_t>(j)];
        if (r < dist[static_cast<std::size_t>(j)]) {
          path[static_cast<std::size_t>(j)] = i;
          dist[static_cast<std::size_t>(j)] = r;
        }
        const double dj = dist[static_cast<std::size_t>(j)];
        if (dj < lowest || (dj == lowest && row4col[static_cast<std::size_t>(j)] < 0)) {
          lowest = dj;
          best_index = k;
        }
      }
      // All entries are finite and n <= m, so a free column is always reachable.
      min_val = lowest;
      const int j = remaining[static_cast<std::size_t>(best_index)];
      if (row4col[static_cast<std::size_t>(j)] < 0) {
        sink = j;
      } else {
        i = row4col[static_cast<std::size_t>(j)];
      }
      scanned_col[static_cast<std::size_t>(j)] = 1;
      remaining[static_cast<std::size_t>(best_index)] = remaining[static_cast<std::size_t>(--n_remaining)];
    }
    // Dual update keeps reduced costs >= 0 and 0 on the (new) matching.
    u[static_cast<std::size_t>(cur)] += min_val;
    for (int r = 0; r < n; ++r) {
      if (scanned_row[static_cast<std::size_t>(r)] && r != cur) {
        u[static_cast<std::size_t>(r)] += min_val - dist[static_cast<std::size_t>(col4row[static_cast<std::size_t>(r)])];
      }
    }
    for (int j = 0; j < m; ++j) {
      if (scanned_col[static_cast<std::size_t>(j)]) v[static_cast<std::size_t>(j)] -= min_val - dist[static_cast<std::size_t>(j)];
    }
    // Augment along the path back to `cur`.
    int j = sink;
    while (true) {
      const int r = path[static_cast<std::size_t>(j)];
      row4col[static_cast<std::size_t>(j)] = r;
      std::swap(col4row[static_cast<std::size_t>(r)], j);
      if (r == cur) break;
    }
  }
  return col4row;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(static_cast<std::size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[static_cast<std::size_t>(x)] != x) {
      parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
      x = parent[static_cast<std::size_t>(x)];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[static_cast<std::size_t>(a)] = b;
  }
};

/// Solves one component (given by its row and column lists) exactly, writing into `out`.
void solve_component(const CostMatrix& costs, const std::vector<int>& rows, const std::vector<int>& cols,
                     AssignmentResult& out) {
  const bool transpose = rows.size() > cols.size();
  const std::vector<int>& small = transpose ? cols : rows;  // the side that is fully assigned
  const std::vector<int>& large = transpose ? rows : cols;
  const int n = static_cast<int>(small.size());
  const int m = static_cast<int>(large.size());
  auto at = [&](int a, int b) {
    return transpose ? costs(large[static_cast<std::size_t>(b)], small[static_cast<std::size_t>(a)])
                     : costs(small[static_cast<std::size_t>(a)], large[static_cast<std::size_t>(b)]);
  };
  bool any_forbidden = false;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < m; ++b) {
      const double v = at(a, b);
      if (v == CostMatrix::kForbidden) {
        any_forbidden = true;
      } else {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  // Forbidden pairs get a cost so large that using one fewer of them always pays:
  // allowed costs are shifted to [0, hi - lo] and big > n * (hi - lo), so the padded optimum has
  // the most allowed pairs, then the least cost.
  const double big = (static_cast<double>(n) + 1.0) * (hi - lo + 1.0);
  std::vector<double> c(static_cast<std::size_t>(n) * static_cast<std::size_t>(m));
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < m; ++b) {
      const double v = at(a, b);
      c[static_cast<std::size_t>(a) * m + b] = (any_forbidden && v == CostMatrix::kForbidden) ? big : v - lo;
    }
  }
  const std::vector<int> assign = solve_dense(c, n, m);
  for (int a = 0; a < n; ++a) {
    const int b = assign[static_cast<std::size_t>(a)];
    const int r = transpose ? large[static_cast<std::size_t>(b)] : small[static_cast<std::size_t>(a)];
    const int col = transpose ? small[static_cast<std::size_t>(a)] : large[static_cast<std::size_t>(b)];
    if (!costs.allowed(r, col)) continue;
    out.col_for_row[static_cast<std::size_t>(r)] = col;
    out.row_for_col[static_cast<std::size_t>(col)] = r;
    out.total_cost += costs(r, col);
    ++out.assigned;
  }
}

}  // namespace

AssignmentResult HungarianSolver::solve(const CostMatrix& costs) const {
  costs.validate();
  const int n = costs.rows();
  const int m = costs.cols();
  AssignmentResult out = empty_result(n, m);
  if (n == 0 || m == 0) return out;

  // Connected components of the bipartite graph of allowed pairs (rows 0..n-1, columns n..n+m-1).
  UnionFind uf(n + m);
  bool any_forbidden = false;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < m; ++c) {
      if (costs.allowed(r, c)) {
        uf.unite(r, n + c);
      } else {
        any_forbidden = true;
      }
    }
  }
  if (!any_forbidden) {
    std::vector<int> rows(static_cast<std::size_t>(n)), cols(static_cast<std::size_t>(m));
    std::iota(rows.begin(), rows.end(), 0);
    std::iota(cols.begin(), cols.end(), 0);
    solve_component(costs, rows, cols, out);
    out.components = 1;
    return out;
  }
  std::vector<int> root_index(static_cast<std::size_t>(n + m), -1);
  std::vector<std::vector<int>> comp_rows, comp_cols;
  for (int x = 0; x < n + m; ++x) {
    const int root = uf.find(x);
    if (root_index[static_cast<std::size_t>(root)] < 0) {
      root_index[static_cast<std::size_t>(root)] = static_cast<int>(comp_rows.size());
      comp_rows.emplace_back();
      comp_cols.emplace_back();
    }
    const auto k = static_cast<std::size_t>(root_index[static_cast<std::size_t>(root)]);
    if (x < n) {
      comp_rows[k].push_back(x);
    } else {
      comp_cols[k].push_back(x - n);
    }
  }
  for (std::size_t k = 0; k < comp_rows.size(); ++k) {
    if (comp_rows[k].empty() || comp_cols[k].empty()) continue;  // isolated row or column
    solve_component(costs, comp_rows[k], comp_cols[k], out);
    ++out.components;
  }
  return out;
}

AssignmentResult GreedySolver::solve(const CostMatrix& costs) const {
  costs.validate();
  const int n = costs.rows();
  const int m = costs.cols();
  AssignmentResult out = empty_result(n, m);
  std::vector<std::tuple<double, int, int>> pairs;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < m; ++c) {
      if (costs.allowed(r, c)) pairs.emplace_back(costs(r, c), r, c);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [cost, r, c] : pairs) {
    if (out.col_for_row[static_cast<std::size_t>(r)] >= 0 || out.row_for_col[static_cast<std::size_t>(c)] >= 0) continue;
    out.col_for_row[static_cast<std::size_t>(r)] = c;
    out.row_for_col[static_cast<std::size_t>(c)] = r;
    out.total_cost += cost;
    ++out.assigned;
  }
  out.components = 1;
  return out;
}

std::unique_ptr<AssignmentSolver> make_assignment_solver(const std::string& name) {
  if (name == "hungarian") return std::make_unique<HungarianSolver>();
  if (name == "greedy") return std::make_unique<GreedySolver>();
  throw std::invalid_argument("assignment solver '" + name + "': expected 'hungarian' or 'greedy'");
}

}  // namespace tidewatch::tracking
