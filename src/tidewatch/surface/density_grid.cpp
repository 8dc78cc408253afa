#include "tidewatch/surface/density_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tidewatch::surface {
namespace {

[[noreturn]] void bad(const std::string& field, double v, const std::string& expected) {
  throw std::invalid_argument("density options: " + field + " = " + std::to_string(v) + ": expected " + expected);
}

inline std::uint16_t sat16(int v) { return static_cast<std::uint16_t>(v > 65535 ? 65535 : v); }

// One running-sum pass along an axis with `stride` between consecutive cells and `len` cells, for
// `lines` lines whose first cells are given by start(i). Window radius r.
template <class Start>
void running_sum_pass(const std::uint16_t* in, std::uint16_t* out, int len, long stride, long lines, Start start,
                      int r) {
  for (long l = 0; l < lines; ++l) {
    const long s = start(l);
    const std::uint16_t* src = in + s;
    std::uint16_t* dst = out + s;
    int acc = 0;
    for (int i = 0; i < std::min(r, len); ++i) acc += src[i * stride];
    for (int i = 0; i < len; ++i) {
      if (i + r < len) acc += src[(i + r) * stride];
      if (i - r - 1 >= 0) acc -= src[(i - r - 1) * stride];
      dst[i * stride] = sat16(acc);
    }
  }
}

// Pass along an outer axis (y or z) processing whole contiguous rows at once (vectorisable): `row` is
// the number of contiguous cells per step, `len` the steps, for `blocks` blocks of len*row cells.
void running_sum_rows(const std::uint16_t* in, std::uint16_t* out, long row, int len, long blocks, int r,
                      std::vector<int>& acc) {
  acc.assign(static_cast<std::size_t>(row), 0);
  int* a = acc.data();
  for (long b = 0; b < blocks; ++b) {
    const std::uint16_t* src = in + b * row * len;
    std::uint16_t* dst = out + b * row * len;
    std::fill(acc.begin(), acc.end(), 0);
    for (int i = 0; i < std::min(r, len); ++i) {
      const std::uint16_t* s = src + i * row;
      for (long x = 0; x < row; ++x) a[x] += s[x];
    }
    for (int i = 0; i < len; ++i) {
      if (i + r < len) {
        const std::uint16_t* s = src + (i + r) * row;
        for (long x = 0; x < row; ++x) a[x] += s[x];
      }
      if (i - r - 1 >= 0) {
        const std::uint16_t* s = src + (i - r - 1) * row;
        for (long x = 0; x < row; ++x) a[x] -= s[x];
      }
      std::uint16_t* d = dst + i * row;
      for (long x = 0; x < row; ++x) d[x] = sat16(a[x]);
    }
  }
}

}  // namespace

void validate(const DensityOptions& o) {
  if (!(o.voxel_size_m >= 0.01 && o.voxel_size_m <= 5.0)) bad("voxel_size_m", o.voxel_size_m, "[0.01, 5]");
  if (!(o.min_obstacle_size_m >= 0.01 && o.min_obstacle_size_m <= 20.0))
    bad("min_obstacle_size_m", o.min_obstacle_size_m, "[0.01, 20]");
  if (!(o.required_fraction >= 0.0 && o.required_fraction <= 10.0))
    bad("required_fraction", o.required_fraction, "[0, 10]");
  if (o.min_required_points < 1 || o.min_required_points > 100000)
    bad("min_required_points", o.min_required_points, "[1, 100000]");
  if (!(o.focal_px >= 1.0 && o.focal_px <= 1e6)) bad("focal_px", o.focal_px, "[1, 1e6]");
  if (!(o.baseline_m >= 0.001 && o.baseline_m <= 100.0)) bad("baseline_m", o.baseline_m, "[0.001, 100]");
  if (!(o.disparity_noise_px >= 0.0 && o.disparity_noise_px <= 10.0))
    bad("disparity_noise_px", o.disparity_noise_px, "[0, 10]");
  if (!(o.max_height_m > 0.0 && o.max_height_m <= 100.0)) bad("max_height_m", o.max_height_m, "(0, 100]");
  if (!(o.max_range_m > 0.0 && o.max_range_m <= 1000.0)) bad("max_range_m", o.max_range_m, "(0, 1000]");
  if (o.max_grid_cells < 1) bad("max_grid_cells", static_cast<double>(o.max_grid_cells), ">= 1");
  if (!(o.thin_within_m >= 0.0 && std::isfinite(o.thin_within_m))) bad("thin_within_m", o.thin_within_m, "a finite number >= 0");
}

int box_size_voxels(const DensityOptions& o) {
  int k = static_cast<int>(std::lround(o.min_obstacle_size_m / o.voxel_size_m));
  if (k < 1) k = 1;
  if (k % 2 == 0) ++k;
  return k;
}

double required_density(const DensityOptions& o, double range_m, double point_fraction) {
  const double z = std::max(range_m, 1e-3);
  const double pixels = std::pow(o.focal_px * o.min_obstacle_size_m / z, 2.0);
  const double box_depth = box_size_voxels(o) * o.voxel_size_m;
  const double dz = z * z * o.disparity_noise_px / (o.focal_px * o.baseline_m);
  const double depth_share = dz > 0.0 ? std::min(1.0, box_depth / (2.0 * dz)) : 1.0;
  return std::max(static_cast<double>(o.min_required_points),
                  o.required_fraction * pixels * depth_share * point_fraction * thinning_share(o, z));
}

double thinning_range_m(const DensityOptions& o, double face_points) {
  if (!(face_points > 0.0)) return 0.0;
  return o.focal_px * o.min_obstacle_size_m / std::sqrt(face_points);
}

double thinning_share(const DensityOptions& o, double range_m) {
  if (!(o.thin_within_m > 0.0)) return 1.0;
  return std::min(1.0, (range_m * range_m) / (o.thin_within_m * o.thin_within_m));
}

namespace {

// `points` are counted; with a cut, only those it keeps, compacted into *kept in order. *kept may be
// `points` itself: point i is copied out before it is written anywhere, and written to slot i or earlier.
void voxelise_points(const std::vector<Point3f>& points, std::vector<Point3f>* kept, const WaterLevelCut* cut,
                     const PlaneFrame& frame, const DensityOptions& options, VoxelGrid& grid,
                     std::size_t uncut_from = std::numeric_limits<std::size_t>::max()) {
  validate(options);
  const double v = options.voxel_size_m;
  grid.voxel_size_m = v;
  // Clear the cells the previous call counted (the buffer is otherwise all zero).
  for (const std::int32_t c : grid.point_cell) {
    if (c >= 0 && static_cast<std::size_t>(c) < grid.counts.size()) grid.counts[static_cast<std::size_t>(c)] = 0;
  }
  const Eigen::Matrix3f rot = frame.rotation.cast<float>();
  const Eigen::Vector3f org = frame.origin.cast<float>();
  const float rmax = static_cast<float>(options.max_range_m);
  const float hmax = static_cast<float>(options.max_height_m);
  // Bounding box of the points inside the limits.
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = Eigen::Vector3f::Constant(std::numeric_limits<float>::lowest());
  std::size_t inside = 0;
  const std::size_t n_in = points.size();
  grid.plane_points.resize(n_in);
  std::size_t n = 0;  // points counted (all, or those the cut keeps)
  for (std::size_t i = 0; i < n_in; ++i) {
    const Point3f p = points[i];
    const Eigen::Vector3f q = rot * (p - org);
    grid.plane_points[n] = q;
    if (cut != nullptr) {
      // Written to the next free slot and kept there when the cut keeps it (no branch for the copy).
      (*kept)[n] = p;
      if (!cut->keeps(q.y(), q.z()) && i < uncut_from) continue;
    }
    ++n;
    if (std::abs(q.x()) > rmax || std::abs(q.y()) > rmax || q.z() > hmax || q.z() < -hmax) continue;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
    ++inside;
  }
  if (cut != nullptr) kept->resize(n);
  grid.plane_points.resize(n);
  grid.point_cell.assign(n, -1);
  if (inside == 0) {
    grid.dims = {0, 0, 0};
    grid.counts.clear();
    grid.row_spans.clear();
    return;
  }
  grid.origin = lo.cast<double>();
  std::array<int, 3> dims{};
  long cells = 1;
  for (int a = 0; a < 3; ++a) {
    dims[static_cast<std::size_t>(a)] = static_cast<int>(std::floor((hi[a] - lo[a]) / v)) + 1;
    cells *= dims[static_cast<std::size_t>(a)];
  }
  if (cells > options.max_grid_cells) {
    throw std::invalid_argument("voxelise: the occupied region needs " + std::to_string(cells) +
                                " cells > max_grid_cells " + std::to_string(options.max_grid_cells) +
                                "; raise density.voxel_size_m or lower the range/height limits");
  }
  grid.dims = dims;
  grid.counts.resize(static_cast<std::size_t>(cells), 0);  // all zero: cleared cell by cell above
  grid.row_spans.assign(static_cast<std::size_t>(dims[1]) * static_cast<std::size_t>(dims[2]), RowSpan{});
  const float inv = static_cast<float>(1.0 / v);
  // Neighbouring points mostly share a cell and a row: the count of a run of one cell and the x range of
  // a run of one row are kept in locals and folded into the arrays when the cell or row changes (a
  // count or span updated per point chains every point through memory). The same saturating counts
  // (min(65535, n)) and spans as one update per point.
  long run_cell = -1;
  unsigned run_count = 0;
  std::size_t run_row = 0;
  int run_x_lo = 0, run_x_hi = -1;  // empty
  const auto fold_cell = [&] {
    if (run_cell < 0) return;
    std::uint16_t& c = grid.counts[static_cast<std::size_t>(run_cell)];
    c = static_cast<std::uint16_t>(std::min<unsigned>(65535u, c + run_count));
  };
  const auto fold_row = [&] {
    if (run_x_hi < run_x_lo) return;
    RowSpan& span = grid.row_spans[run_row];
    if (span.empty()) {
      span = {run_x_lo, run_x_hi + 1};
    } else {
      span.begin = std::min(span.begin, run_x_lo);
      span.end = std::max(span.end, run_x_hi + 1);
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& q = grid.plane_points[i];
    if (std::abs(q.x()) > rmax || std::abs(q.y()) > rmax || q.z() > hmax || q.z() < -hmax) continue;
    const int ix = std::min(dims[0] - 1, static_cast<int>((q.x() - lo.x()) * inv));
    const int iy = std::min(dims[1] - 1, static_cast<int>((q.y() - lo.y()) * inv));
    const int iz = std::min(dims[2] - 1, static_cast<int>((q.z() - lo.z()) * inv));
    const long idx = grid.index(ix, iy, iz);
    const std::size_t row = static_cast<std::size_t>(iz) * static_cast<std::size_t>(dims[1]) + static_cast<std::size_t>(iy);
    if (row != run_row || run_x_hi < run_x_lo) {
      fold_row();
      run_row = row;
      run_x_lo = run_x_hi = ix;
    } else {
      run_x_lo = std::min(run_x_lo, ix);
      run_x_hi = std::max(run_x_hi, ix);
    }
    grid.point_cell[i] = static_cast<std::int32_t>(idx);
    if (idx != run_cell) {
      fold_cell();
      run_cell = idx;
      run_count = 0;
    }
    ++run_count;
  }
  fold_cell();
  fold_row();
}

}  // namespace

void voxelise(const std::vector<Point3f>& points, const PlaneFrame& frame, const DensityOptions& options,
              VoxelGrid& grid) {
  voxelise_points(points, nullptr, nullptr, frame, options, grid);
}

void voxelise_above(std::vector<Point3f>& points, const WaterLevelCut& cut, const PlaneFrame& frame,
                    const DensityOptions& options, VoxelGrid& grid, std::size_t uncut_from) {
  voxelise_points(points, &points, &cut, frame, options, grid, uncut_from);
}

void box_filter(const std::vector<std::uint16_t>& counts, const std::array<int, 3>& dims, int k,
                std::vector<std::uint16_t>& out, std::vector<std::uint16_t>& tmp) {
  if (k < 1 || k % 2 == 0) throw std::invalid_argument("box_filter: k must be odd and >= 1, got " + std::to_string(k));
  const long nx = dims[0], ny = dims[1], nz = dims[2];
  const long cells = nx * ny * nz;
  if (static_cast<long>(counts.size()) != cells) throw std::invalid_argument("box_filter: counts size != dims");
  out.resize(static_cast<std::size_t>(cells));
  tmp.resize(static_cast<std::size_t>(cells));
  if (cells == 0) return;
  const int r = k / 2;
  std::vector<int> acc;
  // x: along contiguous rows.
  running_sum_pass(counts.data(), tmp.data(), static_cast<int>(nx), 1, ny * nz, [nx](long l) { return l * nx; }, r);
  // y: rows of nx cells, ny steps, nz blocks.
  running_sum_rows(tmp.data(), out.data(), nx, static_cast<int>(ny), nz, r, acc);
  // z: planes of nx*ny cells, nz steps, one block.
  running_sum_rows(out.data(), tmp.data(), nx * ny, static_cast<int>(nz), 1, r, acc);
  out.swap(tmp);
}

namespace {

RowSpan span_union(RowSpan a, RowSpan b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return {std::min(a.begin, b.begin), std::max(a.end, b.end)};
}

// One running sum along y (stride = nx) or z (stride = nx * ny) over the rows' spans only. Rows are
// addressed as (line, step): row index = base(line) + step * row_step, `steps` steps per line. acc holds,
// per cell of one line's cross-section, the sum of the window's rows; a row adds and later subtracts
// exactly its own span, so cells outside every span of the window stay 0 without being visited.
template <class RowOf>
void span_running_sum(const std::uint16_t* in, const std::vector<RowSpan>& in_spans, std::uint16_t* out,
                      std::vector<RowSpan>& out_spans, long nx, int steps, long lines, long cross_rows,
                      RowOf row_of, int r, std::vector<int>& acc) {
  acc.assign(static_cast<std::size_t>(cross_rows * nx), 0);
  for (long line = 0; line < lines; ++line) {
    // cross_rows rows advance together (z pass: a plane's ny rows; y pass: one row).
    const auto add = [&](int step, int sign) {
      for (long c = 0; c < cross_rows; ++c) {
        const long row = row_of(line, step, c);
        const RowSpan s = in_spans[static_cast<std::size_t>(row)];
        const std::uint16_t* src = in + row * nx;
        int* a = acc.data() + c * nx;
        if (sign > 0) {
          for (int x = s.begin; x < s.end; ++x) a[x] += src[x];
        } else {
          for (int x = s.begin; x < s.end; ++x) a[x] -= src[x];
        }
      }
    };
    for (int i = 0; i < std::min(r, steps); ++i) add(i, +1);
    for (int i = 0; i < steps; ++i) {
      if (i + r < steps) add(i + r, +1);
      if (i - r - 1 >= 0) add(i - r - 1, -1);
      for (long c = 0; c < cross_rows; ++c) {
        RowSpan s{};
        for (int j = std::max(0, i - r); j <= std::min(steps - 1, i + r); ++j) {
          s = span_union(s, in_spans[static_cast<std::size_t>(row_of(line, j, c))]);
        }
        const long row = row_of(line, i, c);
        out_spans[static_cast<std::size_t>(row)] = s;
        std::uint16_t* dst = out + row * nx;
        const int* a = acc.data() + c * nx;
        for (int x = s.begin; x < s.end; ++x) dst[x] = sat16(a[x]);
      }
    }
    // The window is empty again only after its last rows are subtracted; clear for the next line.
    for (int i = std::max(0, steps - r - 1); i < steps; ++i) add(i, -1);
  }
}

}  // namespace

void box_filter_spans(const std::vector<std::uint16_t>& counts, const std::array<int, 3>& dims, int k,
                      const std::vector<RowSpan>& spans, std::vector<std::uint16_t>& out,
                      std::vector<RowSpan>& out_spans, std::vector<std::uint16_t>& tmp) {
  if (k < 1 || k % 2 == 0) throw std::invalid_argument("box_filter: k must be odd and >= 1, got " + std::to_string(k));
  const long nx = dims[0], ny = dims[1], nz = dims[2];
  const long cells = nx * ny * nz, rows = ny * nz;
  if (static_cast<long>(counts.size()) != cells) throw std::invalid_argument("box_filter: counts size != dims");
  if (static_cast<long>(spans.size()) != rows) throw std::invalid_argument("box_filter: spans size != rows");
  out.resize(static_cast<std::size_t>(cells));
  tmp.resize(static_cast<std::size_t>(cells));
  out_spans.assign(static_cast<std::size_t>(rows), RowSpan{});
  if (cells == 0) return;
  const int r = k / 2;
  // x: each row's span grown by r (counts is dense and exact, so reading it past the span is fine).
  std::vector<RowSpan> x_spans(static_cast<std::size_t>(rows));
  for (long row = 0; row < rows; ++row) {
    const RowSpan s = spans[static_cast<std::size_t>(row)];
    if (s.empty()) continue;
    if (s.begin < 0 || s.end > nx) throw std::invalid_argument("box_filter: a row span lies outside the grid");
    const RowSpan g{std::max(0, s.begin - r), static_cast<int>(std::min<long>(nx, s.end + r))};
    x_spans[static_cast<std::size_t>(row)] = g;
    const std::uint16_t* src = counts.data() + row * nx;
    std::uint16_t* dst = tmp.data() + row * nx;
    int acc = 0;
    for (int x = g.begin; x < std::min(g.begin + r, static_cast<int>(nx)); ++x) acc += src[x];
    for (int x = g.begin; x < g.end; ++x) {
      if (x + r < nx) acc += src[x + r];
      if (x - r - 1 >= 0) acc -= src[x - r - 1];
      dst[x] = sat16(acc);
    }
  }
  std::vector<int> acc;
  // y: per plane z, rows y step by one.
  std::vector<RowSpan> y_spans(static_cast<std::size_t>(rows));
  span_running_sum(tmp.data(), x_spans, out.data(), y_spans, nx, static_cast<int>(ny), nz, 1,
                   [ny](long z, int y, long) { return z * ny + y; }, r, acc);
  // z: whole planes step by one; the ny rows of a plane advance together.
  span_running_sum(out.data(), y_spans, tmp.data(), out_spans, nx, static_cast<int>(nz), 1, ny,
                   [ny](long, int z, long y) { return z * ny + y; }, r, acc);
  out.swap(tmp);
}

void threshold_density(const VoxelGrid& grid, const PlaneFrame& frame, const DensityOptions& options,
                       double point_fraction, DensityResult& result, std::vector<std::uint16_t>& tmp) {
  validate(options);
  result.box_voxels = box_size_voxels(options);
  const long cells = grid.cells();
  if (static_cast<long>(grid.counts.size()) != cells || static_cast<long>(grid.row_spans.size()) != grid.dims[1] * static_cast<long>(grid.dims[2])) {
    throw std::invalid_argument("threshold_density: the grid's counts / row spans do not match its dims (not from voxelise)");
  }
  box_filter_spans(grid.counts, grid.dims, result.box_voxels, grid.row_spans, result.density, result.spans, tmp);
  // The mask is all zero but where the previous call marked it.
  for (const long c : result.marked) {
    if (static_cast<std::size_t>(c) < result.mask.size()) result.mask[static_cast<std::size_t>(c)] = 0;
  }
  result.mask.resize(static_cast<std::size_t>(cells), 0);
  result.marked.clear();
  result.marked_cells = 0;
  if (cells == 0) return;
  // required(Z) is at least the floor, so cells below it are skipped without computing their range.
  const double floor_points = required_density(options, 1e9, point_fraction);
  const int floor_int = static_cast<int>(std::ceil(floor_points - 1e-9));
  const std::uint16_t* d = result.density.data();
  std::uint8_t* m = result.mask.data();
  // required(Z) of the header, in terms of Z^2 (no root, no pow): the range of a plane-frame point c is
  // |R^T c + o| = |c + R o| for the frame's rotation R and origin o.
  const Eigen::Vector3d shift = frame.rotation * frame.origin;
  const double fs2 = std::pow(options.focal_px * options.min_obstacle_size_m, 2.0);
  const double box_depth = box_size_voxels(options) * options.voxel_size_m;
  const double spread_per_z2 = options.disparity_noise_px / (options.focal_px * options.baseline_m);
  const double scale = options.required_fraction * point_fraction;
  const double inv_thin2 = options.thin_within_m > 0.0 ? 1.0 / (options.thin_within_m * options.thin_within_m) : 0.0;
  const auto required_at = [&](double z2) {
    z2 = std::max(z2, 1e-6);
    const double dz = z2 * spread_per_z2;
    const double depth_share = dz > 0.0 ? std::min(1.0, box_depth / (2.0 * dz)) : 1.0;
    const double thin = inv_thin2 > 0.0 ? std::min(1.0, z2 * inv_thin2) : 1.0;
    return std::max(static_cast<double>(options.min_required_points), scale * (fs2 / z2) * depth_share * thin);
  };
  for (int z = 0; z < grid.dims[2]; ++z) {
    for (int y = 0; y < grid.dims[1]; ++y) {
      const RowSpan span = result.spans[static_cast<std::size_t>(z) * static_cast<std::size_t>(grid.dims[1]) + static_cast<std::size_t>(y)];
      const long row = grid.index(0, y, z);
      const Eigen::Vector3d c0 = grid.cell_centre(0, y, z) + shift;  // x varies along the row
      for (int x = span.begin; x < span.end; ++x) {
        const int value = d[row + x];
        if (value < floor_int) continue;
        const double cx = c0.x() + grid.voxel_size_m * x;
        const double z2 = cx * cx + c0.y() * c0.y() + c0.z() * c0.z();
        if (value >= required_at(z2)) {
          m[row + x] = 1;
          result.marked.push_back(row + x);
        }
      }
    }
  }
  result.marked_cells = static_cast<long>(result.marked.size());
}

}  // namespace tidewatch::surface
