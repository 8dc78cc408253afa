// Every file of the fuzz seed corpora (fuzz/corpus/<target>/) through the reader its target drives, with
// the target's own checks: a reader either returns or throws its documented error, never crashes, hangs
// or throws something else. Files named cut_*, flip_*, bad_* or regress-* (inputs a fuzzer found) may be
// refused; every other seed was written by the project's own writers and must be read.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <sstream>

#include "tidewatch/baseline/water_model.hpp"
#include "tidewatch/core/params.hpp"
#include "tidewatch/io/image_file.hpp"
#include "tidewatch/io/imu.hpp"
#include "tidewatch/io/modd2_annotations.hpp"
#include "tidewatch/io/point_cloud_io.hpp"
#include "tidewatch/io/stereo_calibration.hpp"
#include "tidewatch/link/frame_transport.hpp"
#include "tidewatch/link/mavlink.hpp"
#include "tidewatch/sim/maritime_truth.hpp"
#include "tidewatch/surface/config.hpp"
#include "tidewatch/underwater/config.hpp"

namespace fs = std::filesystem;
using namespace tidewatch;

namespace {

const fs::path kCorpus = fs::path(TIDEWATCH_SOURCE_DIR) / "fuzz" / "corpus";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool may_be_refused(const fs::path& p) {
  const std::string n = p.filename().string();
  for (const char* prefix : {"cut_", "flip_", "bad_", "regress-"}) {
    if (n.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

/// Reads one input; returns false when the reader refused it with its documented error.
using Replay = std::function<bool(const std::string& bytes, const fs::path& file)>;

template <class Error, class F>
bool refused_with(F&& f) {
  try {
    f();
    return true;
  } catch (const Error&) {
    return false;
  }
}

template <class Config>
bool load_config(bool yaml, const std::string& text) {
  Config config;
  ParamList list = describe(config);
  return refused_with<ConfigError>([&] {
    if (yaml) {
      list.load_yaml_text(text, "corpus");
    } else {
      std::istringstream lines(text);
      std::string line;
      while (std::getline(lines, line)) list.set_assignment(line);
    }
  });
}

const std::map<std::string, Replay>& replays() {
  static const std::map<std::string, Replay> r = {
      {"point_cloud",
       [](const std::string& b, const fs::path& f) {
         const std::string ext = f.extension().string();
         bool any = false;
         any |= refused_with<io::PointCloudError>([&] { io::parse_pcd(b, f.string()); }) && ext == ".pcd";
         any |= refused_with<io::PointCloudError>([&] { io::parse_ply(b, f.string()); }) && ext == ".ply";
         any |= refused_with<io::PointCloudError>([&] { io::parse_kitti_bin(b, f.string()); }) && ext == ".bin";
         return any;
       }},
      {"calibration",
       [](const std::string& b, const fs::path& f) {
         return refused_with<io::CalibrationError>([&] { io::parse_stereo_calibration(b, f.string()); });
       }},
      {"imu",
       [](const std::string& b, const fs::path& f) {
         if (b.empty()) return false;
         static const char* const kColumns[] = {"roll,pitch,yaw", "roll,pitch", "skip,roll,pitch", "_,pitch,roll,yaw"};
         io::ImuFormat format;
         format.columns = kColumns[static_cast<unsigned char>(b[0]) % 4];
         format.units = (b[0] & 4) ? "rad" : "deg";
         return refused_with<io::ImuError>([&] { io::parse_imu_text(b.substr(1), format, f.string()); });
       }},
      {"modd2_annotation",
       [](const std::string&, const fs::path& f) {
         return refused_with<io::AnnotationError>([&] { io::read_modd2_annotation(f.string()); });
       }},
      {"maritime_truth",
       [](const std::string& b, const fs::path& f) {
         return refused_with<sim::TruthError>([&] { sim::parse_maritime_truth(b, f.string()); });
       }},
      {"water_model",
       [](const std::string& b, const fs::path& f) {
         return refused_with<baseline::ModelError>([&] { baseline::parse_model(b, f.string()); });
       }},
      {"config",
       [](const std::string& b, const fs::path&) {
         if (b.empty()) return false;
         const bool yaml = (b[0] & 1) == 0;
         const bool a = load_config<underwater::UnderwaterConfig>(yaml, b.substr(1));
         const bool s = load_config<surface::SurfaceConfig>(yaml, b.substr(1));
         return a || s;  // a valid seed is valid for one of the two config types
       }},
      {"mavlink",
       [](const std::string& b, const fs::path&) {
         link::FrameParser parser;
         const auto frames = parser.push(reinterpret_cast<const std::uint8_t*>(b.data()), b.size());
         return !frames.empty() && parser.stats().crc_errors == 0;
       }},
      {"frame_transport",
       [](const std::string& b, const fs::path& f) {
         link::FrameDecoder decoder(f.string());
         decoder.feed(reinterpret_cast<const std::uint8_t*>(b.data()), b.size());
         int frames = 0;
         const bool ok = refused_with<link::LinkError>([&] {
           while (decoder.next()) ++frames;
         });
         return ok && frames > 0 && decoder.pending_bytes() == 0;
       }},
      {"jpeg_structure",
       [](const std::string& b, const fs::path&) { return io::incomplete_jpeg_reason(b).empty(); }},
  };
  return r;
}

}  // namespace

TEST(CorpusReplay, EveryTargetHasAReplayAndSeeds) {
  if (!fs::is_directory(kCorpus)) GTEST_SKIP() << kCorpus << " is absent";
  for (const auto& entry : fs::directory_iterator(fs::path(TIDEWATCH_SOURCE_DIR) / "fuzz")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fuzz_", 0) != 0 || entry.path().extension() != ".cpp") continue;
    const std::string target = entry.path().stem().string().substr(5);
    EXPECT_TRUE(replays().count(target)) << "no replay for fuzz target " << target;
    EXPECT_TRUE(fs::is_directory(kCorpus / target)) << "no seed corpus for fuzz target " << target;
  }
}

TEST(CorpusReplay, ValidSeedsAreReadAndTheRestRefusedCleanly) {
  if (!fs::is_directory(kCorpus)) GTEST_SKIP() << kCorpus << " is absent";
  int valid = 0, refused = 0;
  for (const auto& [target, replay] : replays()) {
    ASSERT_TRUE(fs::is_directory(kCorpus / target)) << target;
    for (const auto& entry : fs::directory_iterator(kCorpus / target)) {
      const auto start = std::chrono::steady_clock::now();
      const bool read = replay(slurp(entry.path()), entry.path());
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      EXPECT_LT(s, 5.0) << entry.path();
      if (!may_be_refused(entry.path())) {
        EXPECT_TRUE(read) << "valid seed refused: " << entry.path();
      }
      (read ? valid : refused) += 1;
    }
  }
  EXPECT_GT(valid, 20);
  EXPECT_GT(refused, 20);
}

// The fuzzers' findings, each as it was found (the file is also in the corpus as regress-*).
TEST(ReaderRegressions, OpenCvYamlThatWouldHangIsRefusedFirst) {
  // OpenCV 4.6's YAML parser loops forever on this text.
  const std::string text = "%YAML:1.0\n----water-model\nveh-superpixel-water-model\nversion";
  EXPECT_THROW(baseline::parse_model(text, "model.yaml"), baseline::ModelError);
  EXPECT_THROW(io::parse_stereo_calibration(text, "calibration.yaml"), io::CalibrationError);
}

TEST(ReaderRegressions, CalibrationWhoseTopLevelIsNotAMapping) {
  EXPECT_THROW(io::parse_stereo_calibration("<?xml version=\"1.0\"?>\n<opencv_storage>x</opencv_storage>", "c.xml"),
               io::CalibrationError);
  EXPECT_THROW(io::parse_stereo_calibration("%YAML:1.0\n- 1\n- 2\n", "c.yaml"), io::CalibrationError);
}

TEST(ReaderRegressions, GroundTruthNumberBeyondADouble) {
  EXPECT_THROW(sim::parse_maritime_truth("{\"index\": 1e99999}", "t.json"), sim::TruthError);
  EXPECT_THROW(sim::parse_maritime_truth("{\"index\": 99999999999}", "t.json"), sim::TruthError);
}

TEST(ReaderRegressions, MatrixHeaderLargerThanItsData) {
  const std::string text = "%YAML:1.0\n---\nM1: !!opencv-matrix\n   rows: 100000\n   cols: 100000\n   dt: d\n"
                           "   data: [ 1. ]\n";
  try {
    io::parse_stereo_calibration(text, "c.yaml");
    FAIL() << "accepted";
  } catch (const io::CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("100000 x 100000"), std::string::npos) << e.what();
  }
}

TEST(ReaderRegressions, TextThatCrashesOrHangsOpenCvIsRefusedFirst) {
  // A NUL byte in an XML attribute made OpenCV's XML parser dereference a null pointer.
  const std::string xml("<?xml version=\"1.0\"?>\n<opencv_storage>\n<M1 type_id=\0\0\"opencv-matrix\"></M1>\n"
                        "</opencv_storage>\n", 93);
  EXPECT_THROW(io::parse_stereo_calibration(xml, "c.xml"), io::CalibrationError);
  // A line of four dashes made its YAML parser loop (yaml-cpp reads it as a key "----mand").
  const std::string yaml = "%YAML:1.0\n----mand: a\nversion: 1\n";
  EXPECT_THROW(baseline::parse_model(yaml, "m.yaml"), baseline::ModelError);
}
