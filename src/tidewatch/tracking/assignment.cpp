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

// A dense linear assignment problem in progress: row-major costs c (n x m, n <= m, all finite), the dual
// potentials u (rows) and v (columns), and the partial matching.
struct DenseLap {
  const std::vector<double>& c;
  int n, m;
  std::vector<double> u, v;
  std::vector<int> col4row, row4col;

  DenseLap(const std::vector<double>& costs, int rows, int cols)
      : c(costs),
        n(rows),
        m(cols),
        u(static_cast<std::size_t>(rows), 0.0),
        v(static_cast<std::size_t>(cols), 0.0),
        col4row(static_cast<std::size_t>(rows), -1),
        row4col(static_cast<std::size_t>(cols), -1) {}
  double at(int i, int j) const { return c[static_cast<std::size_t>(i) * m + j]; }
};

inline std::size_t sz(int k) { return static_cast<std::size_t>(k); }

// Jonker & Volgenant's column reduction: v_j = column minimum; its row takes the column (keeping the
// smallest v on collisions). Returns per row the number of columns whose minimum it holds.
std::vector<int> column_reduction(DenseLap& p) {
  const int n = p.n;
  std::vector<int> matches(sz(n), 0);
  for (int j = n - 1; j >= 0; --j) {
    int imin = 0;
    double vmin = p.at(0, j);
    for (int i = 1; i < n; ++i) {
      if (p.at(i, j) < vmin) {
        vmin = p.at(i, j);
        imin = i;
      }
    }
    p.v[sz(j)] = vmin;
    if (++matches[sz(imin)] == 1) {
      p.col4row[sz(imin)] = j;
      p.row4col[sz(j)] = imin;
    } else if (p.v[sz(j)] < p.v[sz(p.col4row[sz(imin)])]) {
      const int j1 = p.col4row[sz(imin)];
      p.col4row[sz(imin)] = j;
      p.row4col[sz(j)] = imin;
      p.row4col[sz(j1)] = -1;
    } else {
      p.row4col[sz(j)] = -1;
    }
  }
  return matches;
}

// Reduction transfer for rows that got exactly one column; returns the rows that got none.
std::vector<int> reduction_transfer(DenseLap& p, const std::vector<int>& matches) {
  std::vector<int> free_rows;
  for (int i = 0; i < p.n; ++i) {
    if (matches[sz(i)] == 0) {
      free_rows.push_back(i);
    } else if (matches[sz(i)] == 1) {
      const int j1 = p.col4row[sz(i)];
      double mn = std::numeric_limits<double>::infinity();
      for (int j = 0; j < p.n; ++j) {
        if (j != j1) mn = std::min(mn, p.at(i, j) - p.v[sz(j)]);
      }
      if (std::isfinite(mn)) p.v[sz(j1)] -= mn;
    }
  }
  return free_rows;
}

// One round of augmenting row reduction over the free rows; returns the rows left free.
std::vector<int> augmenting_row_reduction(DenseLap& p, std::vector<int> free_rows) {
  std::size_t k = 0;
  const std::size_t previous = free_rows.size();
  std::vector<int> next_free;
  while (k < previous) {
    const int i = free_rows[k++];
    // The smallest and second smallest reduced cost of row i, and their columns.
    double umin = p.at(i, 0) - p.v[0];
    double usubmin = std::numeric_limits<double>::infinity();
    int j1 = 0;
    int j2 = -1;
    for (int j = 1; j < p.n; ++j) {
      const double h = p.at(i, j) - p.v[sz(j)];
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
    int i0 = p.row4col[sz(j1)];
    const bool strictly = umin < usubmin;
    if (strictly) {
      p.v[sz(j1)] -= usubmin - umin;
    } else if (i0 >= 0) {
      j1 = j2;
      i0 = p.row4col[sz(j2)];
    }
    if (p.col4row[sz(i)] >= 0) p.row4col[sz(p.col4row[sz(i)])] = -1;  // (free rows own no column)
    p.col4row[sz(i)] = j1;
    p.row4col[sz(j1)] = i;
    if (i0 >= 0) {
      p.col4row[sz(i0)] = -1;
      if (strictly) {
        free_rows[--k] = i0;  // continue the augmenting path with the displaced row
      } else {
        next_free.push_back(i0);
      }
    }
  }
  return next_free;
}

/// Square start of Jonker & Volgenant (1987): column reduction, reduction transfer and two rounds of
/// augmenting row reduction. Leaves every assigned row on a column of minimal c_ij - v_j, and sets
/// u_i to that minimum for every row, so all reduced costs are >= 0 and 0 on the partial matching.
void jonker_volgenant_start(DenseLap& p) {
  const int n = p.n;
  std::vector<int> free_rows = reduction_transfer(p, column_reduction(p));
  for (int round = 0; round < 2 && n > 1; ++round) free_rows = augmenting_row_reduction(p, std::move(free_rows));
  // Row potentials: the minimum reduced cost of each row (that of its column when assigned).
  for (int i = 0; i < n; ++i) {
    if (p.col4row[sz(i)] >= 0) {
      p.u[sz(i)] = p.at(i, p.col4row[sz(i)]) - p.v[sz(p.col4row[sz(i)])];
    } else {
      double mn = std::numeric_limits<double>::infinity();
      for (int j = 0; j < n; ++j) mn = std::min(mn, p.at(i, j) - p.v[sz(j)]);
      p.u[sz(i)] = mn;
    }
  }
}

// Rectangular start: u_i = row minimum, v = 0 keeps every reduced cost >= 0 (and v <= 0, which the
// rectangular dual needs for the columns left unassigned); rows whose minimum column is still free take
// it (reduced cost 0, consistent with complementary slackness).
void rectangular_start(DenseLap& p) {
  for (int i = 0; i < p.n; ++i) {
    const double* row = &p.c[sz(i) * sz(p.m)];
    int best = 0;
    for (int j = 1; j < p.m; ++j) {
      if (row[j] < row[best]) best = j;
    }
    p.u[sz(i)] = row[best];
    if (p.row4col[sz(best)] < 0) {
      p.row4col[sz(best)] = i;
      p.col4row[sz(i)] = best;
    }
  }
}

// Scratch of the shortest augmenting path search, kept across rows.
struct PathSearch {
  std::vector<double> dist;
  std::vector<int> path, remaining;
  std::vector<char> scanned_row, scanned_col;
  double min_val = 0.0;

  PathSearch(int n, int m)
      : dist(sz(m)), path(sz(m)), remaining(sz(m)), scanned_row(sz(n)), scanned_col(sz(m)) {}
};

// Dijkstra over the reduced costs from the free row `cur` to the nearest free column, which it returns;
// s.dist, s.path, the scanned sets and s.min_val (the path's length) describe the search.
int shortest_augmenting_path(const DenseLap& p, int cur, PathSearch& s) {
  const double inf = std::numeric_limits<double>::infinity();
  std::fill(s.dist.begin(), s.dist.end(), inf);
  std::fill(s.scanned_row.begin(), s.scanned_row.end(), 0);
  std::fill(s.scanned_col.begin(), s.scanned_col.end(), 0);
  std::iota(s.remaining.begin(), s.remaining.end(), 0);
  int n_remaining = p.m;
  s.min_val = 0.0;
  int i = cur;
  int sink = -1;
  while (sink < 0) {
    s.scanned_row[sz(i)] = 1;
    const double* row = &p.c[sz(i) * sz(p.m)];
    const double ui = p.u[sz(i)];
    int best_index = -1;
    double lowest = inf;
    for (int k = 0; k < n_remaining; ++k) {
      const int j = s.remaining[sz(k)];
      const double r = s.min_val + row[j] - ui - p.v[sz(j)];
      if (r < s.dist[sz(j)]) {
        s.path[sz(j)] = i;
        s.dist[sz(j)] = r;
      }
      const double dj = s.dist[sz(j)];
      if (dj < lowest || (dj == lowest && p.row4col[sz(j)] < 0)) {
        lowest = dj;
        best_index = k;
      }
    }
    // All entries are finite and n <= m, so a free column is always reachable.
    s.min_val = lowest;
    const int j = s.remaining[sz(best_index)];
    if (p.row4col[sz(j)] < 0) {
      sink = j;
    } else {
      i = p.row4col[sz(j)];
    }
    s.scanned_col[sz(j)] = 1;
    s.remaining[sz(best_index)] = s.remaining[sz(--n_remaining)];
  }
  return sink;
}

// Dual update (reduced costs stay >= 0 and become 0 on the new matching), then the augmentation along the
// path from `sink` back to `cur`.
void augment(DenseLap& p, int cur, int sink, const PathSearch& s) {
  p.u[sz(cur)] += s.min_val;
  for (int r = 0; r < p.n; ++r) {
    if (s.scanned_row[sz(r)] && r != cur) p.u[sz(r)] += s.min_val - s.dist[sz(p.col4row[sz(r)])];
  }
  for (int j = 0; j < p.m; ++j) {
    if (s.scanned_col[sz(j)]) p.v[sz(j)] -= s.min_val - s.dist[sz(j)];
  }
  int j = sink;
  while (true) {
    const int r = s.path[sz(j)];
    p.row4col[sz(j)] = r;
    std::swap(p.col4row[sz(r)], j);
    if (r == cur) break;
  }
}

/// Dense rectangular problem with n <= m, all entries finite, row-major `c`. Returns the column of
/// each row (every row is assigned). Shortest augmenting paths with Dijkstra over the reduced costs.
std::vector<int> solve_dense(const std::vector<double>& c, int n, int m) {
  DenseLap p(c, n, m);
  if (n == m) {
    jonker_volgenant_start(p);
  } else {
    rectangular_start(p);
  }
  PathSearch search(n, m);
  for (int cur = 0; cur < n; ++cur) {
    if (p.col4row[sz(cur)] >= 0) continue;
    const int sink = shortest_augmenting_path(p, cur, search);
    augment(p, cur, sink, search);
  }
  return p.col4row;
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
