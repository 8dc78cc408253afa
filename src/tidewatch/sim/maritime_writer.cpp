#include "tidewatch/sim/maritime_writer.hpp"

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "tidewatch/io/imu.hpp"
#include "tidewatch/io/stereo_calibration.hpp"
#include "tidewatch/io/stereo_sequence.hpp"
#include "tidewatch/sim/maritime_renderer.hpp"
#include "tidewatch/sim/maritime_truth.hpp"

namespace tidewatch::sim {
namespace fs = std::filesystem;

MaritimeWriteResult write_maritime_sequence(const std::string& dir, const MaritimeSimConfig& config, int frames,
                                            const std::function<void(int)>& progress) {
  if (frames < 1) throw std::invalid_argument("write_maritime_sequence: frames = " + std::to_string(frames) + ", expected >= 1");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir + ": output directory does not exist");
  const MaritimeRenderer renderer(config, frames);
  for (const char* sub : {"framesRectified", "imu", "ground_truth"}) {
    fs::create_directories(fs::path(dir) / sub, ec);
    if (ec) throw std::runtime_error((fs::path(dir) / sub).string() + ": cannot create directory: " + ec.message());
  }
  io::write_stereo_calibration((fs::path(dir) / "calibration.yaml").string(), renderer.calibration());
  {
    MaritimeSimConfig copy = config;
    ParamList list = describe(copy);
    const std::string path = (fs::path(dir) / "sim_config.yaml").string();
    std::ofstream out(path);
    out << "# parameters of `tidewatch sim maritime` that produced this sequence (" << frames << " frames)\n"
        << list.dump_yaml();
    if (!out) throw std::runtime_error(path + ": cannot write");
  }
  const std::string ext = config.output.image_format == "png" ? ".png" : ".jpg";
  std::vector<int> params;
  if (ext == ".jpg") params = {cv::IMWRITE_JPEG_QUALITY, config.output.jpeg_quality};
  MaritimeWriteResult result;
  for (int i = 0; i < frames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const MaritimeStereoFrame frame = renderer.render(i);
    result.render_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string number = io::frame_number(i);
    const std::string left = (fs::path(dir) / "framesRectified" / (number + "L" + ext)).string();
    const std::string right = (fs::path(dir) / "framesRectified" / (number + "R" + ext)).string();
    if (!cv::imwrite(left, frame.left, params)) throw std::runtime_error(left + ": cannot write image");
    if (!cv::imwrite(right, frame.right, params)) throw std::runtime_error(right + ": cannot write image");
    io::write_imu_file((fs::path(dir) / "imu" / (number + ".txt")).string(), frame.imu, config.output.imu_units);
    write_maritime_truth((fs::path(dir) / "ground_truth" / (number + ".json")).string(), frame.truth);
    result.frames_written = i + 1;
    result.obstacle_boxes += static_cast<int>(frame.truth.obstacles.size());
    result.distractor_boxes += static_cast<int>(frame.truth.distractor_boxes.size());
    if (progress) progress(i + 1);
  }
  return result;
}

}  // namespace tidewatch::sim
