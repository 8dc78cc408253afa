// Side by side on the same stereo clouds: the stages after stereo matching as this project does them
// (surface::SurfaceDetector::detect_cloud: IMU-constrained RANSAC on a subsample, density grid, flood fill)
// and the way a PCL user would reach for first: VoxelGrid, SACSegmentation with
// SACMODEL_PERPENDICULAR_PLANE (axis from the IMU, same eps angle and inlier distance), points above
// epsilon, EuclideanClusterExtraction, one box per cluster (its 3D bounding box projected with P1).
// The detector runs twice: with its defaults and with Algorithm 1's steps only (the steps the PCL
// pipeline does). Speed per frame (Google Benchmark) and detection quality on the same frames (box IoU >= 0.5 against the
// renderer's ground truth with the scoring of `detect --score`, printed after the benchmarks).
//
// Built only with -DTIDEWATCH_WITH_PCL=ON (`make pcl-bench`, which installs libpcl-dev).
#include <benchmark/benchmark.h>

#include <pcl/ModelCoefficients.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Dense>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tidewatch/io/stereo_calibration.hpp"
#include "tidewatch/sim/maritime_config.hpp"
#include "tidewatch/sim/maritime_renderer.hpp"
#include "tidewatch/sim/maritime_score.hpp"
#include "tidewatch/surface/detector.hpp"

namespace ts = tidewatch::surface;
namespace sim = tidewatch::sim;

namespace {

struct Frame {
  tidewatch::PointCloud cloud;  // stereo cloud, camera frame, before range limits
  ts::ImuAttitude imu;
  sim::MaritimeFrameTruth truth;
};

struct Data {
  std::vector<Frame> frames;
  ts::StereoGeometry geometry;
};

// Rendered MODD2-size frames of two scenarios, their StereoBM clouds computed once.
const Data& data() {
  static const Data d = [] {
    Data out;
    for (const auto& [scenario, seed] : std::vector<std::pair<std::string, int>>{{"open", 11}, {"reflections", 31}}) {
      sim::MaritimeSimConfig config = sim::MaritimeSimConfig::scenario(scenario);
      config.seed = seed;
      const sim::MaritimeRenderer renderer(config, 4);
      const auto rect = tidewatch::io::rectification_for_rectified_input(renderer.calibration());
      out.geometry = ts::rectified_stereo_geometry(rect.image_size, rect.Q, rect.P1);
      ts::StereoCloud stereo(ts::SurfaceConfig{}.stereo_options(), out.geometry);
      for (int i = 0; i < 4; ++i) {
        const auto f = renderer.render(i);
        out.frames.push_back({stereo.compute(f.left, f.right).cloud, {f.imu.roll_rad, f.imu.pitch_rad, 0.0}, f.truth});
      }
    }
    return out;
  }();
  return d;
}

struct PclOptions {
  double voxel_m = 0.1;            // = density.voxel_size_m
  double eps_angle_deg = 8.0;      // = plane.max_normal_angle_deg
  double inlier_m = 0.08;          // = plane.inlier_threshold_m
  int max_iterations = 200;        // = plane.max_iterations
  double epsilon_m = 0.2;          // = above.epsilon_m
  double cluster_tolerance_m = 0.25;
  int min_cluster_points = 8;      // voxel centroids
};

// The PCL pipeline on one cloud; returns image boxes.
std::vector<cv::Rect2d> pcl_detect(const tidewatch::PointCloud& cloud, const ts::ImuAttitude& imu, const ts::SurfaceDetector& ours,
                                   const PclOptions& o) {
  const ts::SurfaceConfig& config = ours.config();
  pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>);
  in->reserve(cloud.points.size());
  const double rmin2 = config.range.min_range_m * config.range.min_range_m;
  const double rmax2 = config.range.max_range_m * config.range.max_range_m;
  for (const auto& p : cloud.points) {
    const double r2 = p.cast<double>().squaredNorm();
    if (std::isfinite(r2) && r2 >= rmin2 && r2 <= rmax2) in->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr voxels(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(in);
  const float leaf = static_cast<float>(o.voxel_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*voxels);

  const Eigen::Vector3d n_imu = ours.imu_normal(imu);
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setAxis(n_imu.cast<float>());
  seg.setEpsAngle(o.eps_angle_deg * M_PI / 180.0);
  seg.setDistanceThreshold(o.inlier_m);
  seg.setMaxIterations(o.max_iterations);
  seg.setInputCloud(voxels);
  pcl::ModelCoefficients coefficients;
  pcl::PointIndices inliers;
  seg.segment(inliers, coefficients);
  if (coefficients.values.size() != 4) return {};
  Eigen::Vector4d plane(coefficients.values[0], coefficients.values[1], coefficients.values[2], coefficients.values[3]);
  if (plane[3] < 0) plane = -plane;  // the camera (origin) is above the water: height(0) = d > 0

  pcl::PointCloud<pcl::PointXYZ>::Ptr above(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : voxels->points) {
    if (plane[0] * p.x + plane[1] * p.y + plane[2] * p.z + plane[3] > o.epsilon_m) above->push_back(p);
  }
  std::vector<cv::Rect2d> boxes;
  if (above->empty()) return boxes;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(above);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(o.cluster_tolerance_m);
  ec.setMinClusterSize(o.min_cluster_points);
  ec.setMaxClusterSize(10000000);
  ec.setSearchMethod(tree);
  ec.setInputCloud(above);
  ec.extract(clusters);

  const auto& p1 = ours.geometry()->p1;
  const cv::Size size = ours.geometry()->image_size;
  for (const auto& c : clusters) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = -lo;
    for (int i : c.indices) {
      const auto& p = above->points[static_cast<std::size_t>(i)];
      const Eigen::Vector3d v(p.x, p.y, p.z);
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    std::array<Eigen::Vector3d, 8> corners;
    for (int k = 0; k < 8; ++k) {
      corners[static_cast<std::size_t>(k)] =
          Eigen::Vector3d((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
    }
    const ts::ImageBox b = ts::project_cuboid(corners, p1, size.width, size.height, 0.1);
    if (b.area() > 0) boxes.emplace_back(b.x, b.y, b.width, b.height);
  }
  return boxes;
}

struct Tally {
  tidewatch::sim::ScoreTotals score;
  double ms = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The detector with only Algorithm 1's steps, the steps the PCL pipeline does too: one epsilon (the
// paper's 20 cm), no thinning of near points, no local water level, none of the false-match tests
// (floating, support, slope), no merging of fragments. The mirror, enclosure and hidden-base rules need the images and do not
// run on clouds in either configuration.
ts::SurfaceConfig algorithm1_steps_only() {
  ts::SurfaceConfig c;
  c.above.near_epsilon_m = c.above.epsilon_m;
  c.above.thin_face_points = 0.0;
  c.level.enabled = false;
  c.objects.max_base_height_m = 0.0;
  c.objects.max_see_through = 1.0;
  c.objects.min_rise_angle_deg = 0.0;
  c.objects.max_rise_angle_deg = 180.0;
  c.objects.rise_slice_m = 0.0;
  c.objects.merge_gap_m = 0.0;
  return c;
}

// Our stages are reported as counters: the median of each stage's time over the iterations, and the mean
// of their sum over each scenario's frames (the benchmark's time is the mean over all 8 frames; the
// reflections frames, with a boat filling the view, take about twice as long as the open ones).
// Arg: 0 the defaults, 1 Algorithm 1's steps only (algorithm1_steps_only), 2 the defaults without the
// thinning of near points (above.thin_face_points 0, the defaults before 2026-12-17, revision 13).
ts::SurfaceConfig bench_config(long arg) {
  if (arg == 1) return algorithm1_steps_only();
  ts::SurfaceConfig c;
  if (arg == 2) c.above.thin_face_points = 0.0;
  return c;
}

void BM_PostStereo_Ours(benchmark::State& state) {
  const Data& d = data();
  ts::SurfaceDetector detector(bench_config(state.range(0)), d.geometry);
  std::size_t i = 0;
  std::vector<std::vector<double>> stage(8);
  double scenario_ms[2] = {0, 0};
  long scenario_frames[2] = {0, 0};
  for (auto _ : state) {
    const std::size_t k = i++ % d.frames.size();
    const auto& f = d.frames[k];
    auto r = detector.detect_cloud(f.cloud, f.imu);
    benchmark::DoNotOptimize(r.obstacles.data());
    const ts::StageTimes& t = r.times;
    const double values[] = {t.range_ms, t.plane_ms, t.level_ms, t.above_ms, t.density_ms, t.objects_ms, t.boxes_ms, t.post_stereo_ms()};
    for (std::size_t s = 0; s < stage.size(); ++s) stage[s].push_back(values[s]);
    const std::size_t scenario = k < d.frames.size() / 2 ? 0 : 1;  // open frames first, then reflections
    scenario_ms[scenario] += t.post_stereo_ms();
    ++scenario_frames[scenario];
  }
  const char* names[] = {"range_ms", "plane_ms", "level_ms", "above_ms", "density_ms", "objects_ms", "boxes_ms", "stages_ms"};
  for (std::size_t s = 0; s < stage.size(); ++s) state.counters[names[s]] = median(stage[s]);
  state.counters["open_mean_ms"] = scenario_ms[0] / static_cast<double>(std::max(1L, scenario_frames[0]));
  state.counters["reflections_mean_ms"] = scenario_ms[1] / static_cast<double>(std::max(1L, scenario_frames[1]));
}
BENCHMARK(BM_PostStereo_Ours)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PostStereo_Pcl(benchmark::State& state) {
  const Data& d = data();
  ts::SurfaceDetector detector(ts::SurfaceConfig{}, d.geometry);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& f = d.frames[i++ % d.frames.size()];
    auto boxes = pcl_detect(f.cloud, f.imu, detector, PclOptions{});
    benchmark::DoNotOptimize(boxes.data());
  }
}
BENCHMARK(BM_PostStereo_Pcl)->Unit(benchmark::kMillisecond)->UseRealTime();

// Quality on the same frames, printed as a markdown table.
void print_quality() {
  const Data& d = data();
  ts::SurfaceDetector detector(ts::SurfaceConfig{}, d.geometry);
  ts::SurfaceDetector steps_only(algorithm1_steps_only(), d.geometry);
  Tally ours, ours_steps, pcl;
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  for (const auto& f : d.frames) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = detector.detect_cloud(f.cloud, f.imu);
    const auto t1 = std::chrono::steady_clock::now();
    const auto pb = pcl_detect(f.cloud, f.imu, detector, PclOptions{});
    const auto t2 = std::chrono::steady_clock::now();
    const auto rs = steps_only.detect_cloud(f.cloud, f.imu);
    const auto t3 = std::chrono::steady_clock::now();
    // The scoring of `detect --score` (IoU >= 0.5, within 20 m, larger than 20 cm, visible >= 50 %).
    ours.score.add(sim::score_frame(f.truth, r.boxes.kept_rects()));
    pcl.score.add(sim::score_frame(f.truth, pb));
    ours_steps.score.add(sim::score_frame(f.truth, rs.boxes.kept_rects()));
    ours.ms += ms(t0, t1);
    pcl.ms += ms(t1, t2);
    ours_steps.ms += ms(t2, t3);
  }
  const long frames = ours.score.frames;
  std::printf("\n| after stereo, %ld frames (open 11 + reflections 31, 1278x958) | ms/frame (mean) | TP | FP | FN | F-score | aFP |\n",
              frames);
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const auto& [name, t] : std::vector<std::pair<std::string, Tally>>{
           {"tidewatch (defaults)", ours},
           {"tidewatch, Algorithm 1's steps only", ours_steps},
           {"PCL VoxelGrid + SAC perpendicular plane + Euclidean clusters", pcl}}) {
    std::printf("| %s | %.2f | %ld | %ld | %ld | %.3f | %.2f |\n", name.c_str(), t.ms / frames, t.score.tp, t.score.fp,
                t.score.fn, t.score.f_score(), t.score.afp());
  }
  std::printf("| speed ratio (PCL / ours, defaults) | %.1fx | | | | | |\n", pcl.ms / std::max(1e-9, ours.ms));
  std::printf("| speed ratio (PCL / ours, Algorithm 1's steps only) | %.1fx | | | | | |\n",
              pcl.ms / std::max(1e-9, ours_steps.ms));

}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  print_quality();
  return 0;
}
