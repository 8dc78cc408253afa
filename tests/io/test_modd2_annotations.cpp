// MODD2 .mat annotation reader: round trip through files written with matio's own write API,
// and clear errors for missing, foreign, malformed and truncated files.
#include <gtest/gtest.h>

#include <chrono>
#include <iterator>
#include <matio.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tidewatch/io/modd2_annotations.hpp"

namespace tidewatch::io {
namespace {

namespace fs = std::filesystem;

class Modd2Files : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("tidewatch_modd2_") + info->name() + "_" +
                                        std::to_string(reinterpret_cast<std::uintptr_t>(this)));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

/// Column-major copy of a row-major rows x cols table, as MATLAB stores matrices.
std::vector<double> column_major(const std::vector<std::vector<double>>& rows_data, std::size_t cols) {
  std::vector<double> out(rows_data.size() * cols);
  for (std::size_t r = 0; r < rows_data.size(); ++r) {
    for (std::size_t c = 0; c < cols; ++c) out[r + c * rows_data.size()] = rows_data[r][c];
  }
  return out;
}

matvar_t* matrix(const char* name, const std::vector<std::vector<double>>& rows_data, std::size_t cols) {
  std::vector<double> data = column_major(rows_data, cols);
  size_t dims[2] = {rows_data.size(), rows_data.empty() ? 0 : cols};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data.empty() ? nullptr : data.data(), 0);
}

/// Writes a struct variable `struct_name` with the given fields (ownership of the fields passes to the struct).
void write_struct(const std::string& file, const char* struct_name, const std::vector<std::pair<const char*, matvar_t*>>& fields,
                  bool compress) {
  mat_t* mat = Mat_CreateVer(file.c_str(), nullptr, MAT_FT_MAT5);
  ASSERT_NE(mat, nullptr);
  std::vector<const char*> names;
  for (const auto& f : fields) names.push_back(f.first);
  size_t dims[2] = {1, 1};
  matvar_t* s = Mat_VarCreateStruct(struct_name, 2, dims, names.data(), static_cast<unsigned>(names.size()));
  ASSERT_NE(s, nullptr);
  for (const auto& f : fields) Mat_VarSetStructFieldByName(s, f.first, 0, f.second);
  ASSERT_EQ(Mat_VarWrite(mat, s, compress ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(s);
  Mat_Close(mat);
}

const std::vector<std::vector<double>> kObstacles = {{10, 20, 30, 40}, {100.5, 200.25, 5, 6}, {0, 0, 1, 2}};
const std::vector<std::vector<double>> kSeaEdge = {{0, 300}, {640, 310}, {1277, 320}, {50, 301}};

void write_valid(const std::string& file, bool compress) {
  write_struct(file, "annotations", {{"obstacles", matrix("obstacles", kObstacles, 4)}, {"sea_edge", matrix("sea_edge", kSeaEdge, 2)}},
               compress);
}

void expect_error(const std::string& file, const std::vector<std::string>& fragments) {
  try {
    read_modd2_annotation(file);
    FAIL() << "no error for " << file;
  } catch (const AnnotationError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file), std::string::npos) << msg;
    for (const std::string& f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
  }
}

TEST_F(Modd2Files, RoundTripUncompressedAndCompressed) {
  for (bool compress : {false, true}) {
    const std::string file = path(compress ? "z.mat" : "plain.mat");
    write_valid(file, compress);
    const Modd2Annotation a = read_modd2_annotation(file);
    ASSERT_EQ(a.obstacles_px.size(), kObstacles.size());
    for (std::size_t i = 0; i < kObstacles.size(); ++i) {
      EXPECT_EQ(a.obstacles_px[i], cv::Rect2d(kObstacles[i][0], kObstacles[i][1], kObstacles[i][2], kObstacles[i][3])) << i;
    }
    ASSERT_EQ(a.sea_edge_px.size(), kSeaEdge.size());
    for (std::size_t i = 0; i < kSeaEdge.size(); ++i) {
      EXPECT_EQ(a.sea_edge_px[i], cv::Point2d(kSeaEdge[i][0], kSeaEdge[i][1])) << i;
    }
  }
}

TEST_F(Modd2Files, EmptyObstaclesAndOtherNumericClasses) {
  const std::string file = path("empty.mat");
  write_struct(file, "annotations", {{"obstacles", matrix("obstacles", {}, 4)}, {"sea_edge", matrix("sea_edge", kSeaEdge, 2)}},
               false);
  const Modd2Annotation a = read_modd2_annotation(file);
  EXPECT_TRUE(a.obstacles_px.empty());
  EXPECT_EQ(a.sea_edge_px.size(), 4u);

  // int16 obstacles and single-precision sea edge.
  const std::string typed = path("typed.mat");
  std::vector<std::int16_t> o = {1, 2, 3, 4};  // one row
  size_t od[2] = {1, 4};
  std::vector<float> e = {0.5f, 10.f, 7.25f, 8.f};  // two rows, column-major: (0.5, 7.25), (10, 8)
  size_t ed[2] = {2, 2};
  write_struct(typed, "annotations",
               {{"obstacles", Mat_VarCreate("obstacles", MAT_C_INT16, MAT_T_INT16, 2, od, o.data(), 0)},
                {"sea_edge", Mat_VarCreate("sea_edge", MAT_C_SINGLE, MAT_T_SINGLE, 2, ed, e.data(), 0)}},
               true);
  const Modd2Annotation t = read_modd2_annotation(typed);
  ASSERT_EQ(t.obstacles_px.size(), 1u);
  EXPECT_EQ(t.obstacles_px[0], cv::Rect2d(1, 2, 3, 4));
  ASSERT_EQ(t.sea_edge_px.size(), 2u);
  EXPECT_EQ(t.sea_edge_px[0], cv::Point2d(0.5, 7.25));
  EXPECT_EQ(t.sea_edge_px[1], cv::Point2d(10, 8));
}

TEST_F(Modd2Files, MissingFileAndNotAMatFile) {
  expect_error(path("nope.mat"), {"does not exist"});
  const std::string text = path("text.mat");
  std::ofstream(text) << "obstacles = [1 2 3 4];\n";
  expect_error(text, {"not a MATLAB .mat file"});
  expect_error(dir_.string(), {"not a regular file"});
}

TEST_F(Modd2Files, MissingStructWrongKindAndMissingField) {
  const std::string other = path("other.mat");
  write_struct(other, "labels", {{"obstacles", matrix("obstacles", kObstacles, 4)}}, false);
  expect_error(other, {"no variable 'annotations'"});

  const std::string not_struct = path("not_struct.mat");
  {
    mat_t* mat = Mat_CreateVer(not_struct.c_str(), nullptr, MAT_FT_MAT5);
    matvar_t* v = matrix("annotations", kObstacles, 4);
    Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE);
    Mat_VarFree(v);
    Mat_Close(mat);
  }
  expect_error(not_struct, {"'annotations' is not a struct"});

  const std::string no_edge = path("no_edge.mat");
  write_struct(no_edge, "annotations", {{"obstacles", matrix("obstacles", kObstacles, 4)}}, false);
  expect_error(no_edge, {"no field 'sea_edge'", "fields: obstacles"});

  const std::string cell = path("cell.mat");
  size_t cd[2] = {1, 1};
  matvar_t* c = Mat_VarCreate("obstacles", MAT_C_CELL, MAT_T_CELL, 2, cd, nullptr, 0);
  Mat_VarSetCell(c, 0, matrix("", kObstacles, 4));
  write_struct(cell, "annotations", {{"obstacles", c}, {"sea_edge", matrix("sea_edge", kSeaEdge, 2)}}, false);
  expect_error(cell, {"annotations.obstacles", "not a numeric matrix"});
}

TEST_F(Modd2Files, WrongShapeAndBadValues) {
  const std::string three = path("three_columns.mat");
  write_struct(three, "annotations",
               {{"obstacles", matrix("obstacles", {{1, 2, 3}, {4, 5, 6}}, 3)}, {"sea_edge", matrix("sea_edge", kSeaEdge, 2)}}, false);
  expect_error(three, {"annotations.obstacles", "2 x 3", "expected N x 4"});

  const std::string edge = path("edge_shape.mat");
  write_struct(edge, "annotations",
               {{"obstacles", matrix("obstacles", kObstacles, 4)}, {"sea_edge", matrix("sea_edge", {{1, 2, 3}}, 3)}}, false);
  expect_error(edge, {"annotations.sea_edge", "expected N x 2"});

  const std::string nan = path("nan.mat");
  write_struct(nan, "annotations",
               {{"obstacles", matrix("obstacles", {{1, 2, std::nan(""), 4}}, 4)}, {"sea_edge", matrix("sea_edge", kSeaEdge, 2)}},
               false);
  expect_error(nan, {"element (1, 3) is not finite"});

  const std::string negative = path("negative.mat");
  write_struct(negative, "annotations",
               {{"obstacles", matrix("obstacles", {{1, 2, 3, 4}, {1, 2, -3, 4}}, 4)}, {"sea_edge", matrix("sea_edge", kSeaEdge, 2)}},
               false);
  expect_error(negative, {"row 2", "negative width or height"});
}

TEST_F(Modd2Files, TruncatedFilesGiveAnErrorNotACrash) {
  for (bool compress : {false, true}) {
    const std::string full = path(compress ? "full_z.mat" : "full.mat");
    write_valid(full, compress);
    const auto size = fs::file_size(full);
    std::ifstream in(full, std::ios::binary);
    std::vector<char> bytes(size);
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    // Cut inside the header, inside the variable tag, and in the middle / near the end of the data.
    for (std::size_t keep : {std::size_t{60}, std::size_t{136}, static_cast<std::size_t>(size / 2), static_cast<std::size_t>(size - 8)}) {
      const std::string cut = path("cut_" + std::to_string(compress) + "_" + std::to_string(keep) + ".mat");
      std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(keep));
      EXPECT_THROW(read_modd2_annotation(cut), AnnotationError) << "compress " << compress << " keep " << keep;
    }
  }
}

TEST_F(Modd2Files, DimensionsLargerThanTheFileAreRefusedBeforeMatioAllocates) {
  // The obstacles field's dimensions (miINT32 tag, 8 bytes: 3 x 4) patched to (2^31 - 1) x 4: matio would
  // allocate 64 GB for it before reading the 96 bytes of data that are there.
  const std::string file = path("huge.mat");
  write_valid(file, false);
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::string dims("\x05\x00\x00\x00\x08\x00\x00\x00\x03\x00\x00\x00\x04\x00\x00\x00", 16);
  const auto at = bytes.find(dims);
  ASSERT_NE(at, std::string::npos) << "no 3 x 4 dimensions element in the file";
  bytes.replace(at + 8, 4, std::string("\xff\xff\xff\x7f", 4));
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  const auto start = std::chrono::steady_clock::now();
  expect_error(file, {"declares 8589934588 elements"});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
}

TEST(Modd2Path, Layout) {
  EXPECT_EQ(modd2_annotation_path("/d/annotationsV2_rectified", "kope67-00-00004500-00005050", 42),
            "/d/annotationsV2_rectified/kope67-00-00004500-00005050/ground_truth/00000042L.mat");
  EXPECT_THROW(modd2_annotation_path("/d", "s", -1), std::invalid_argument);
}

TEST(Modd2RealData, ReadsEveryFileOfOneSequenceIfPresent) {
  const fs::path root = fs::path(TIDEWATCH_SOURCE_DIR) / ".." / "shared" / "data" / "modd2" / "annotationsV2_rectified";
  if (!fs::is_directory(root)) {
    GTEST_SKIP() << "MODD2 annotations not present at " << root.string() << " (optional real-data check)";
  }
  int files = 0;
  for (const auto& seq : fs::directory_iterator(root)) {
    const fs::path gt = seq.path() / "ground_truth";
    if (!fs::is_directory(gt)) continue;
    for (const auto& f : fs::directory_iterator(gt)) {
      if (f.path().extension() != ".mat") continue;
      const Modd2Annotation a = read_modd2_annotation(f.path().string());
      for (const cv::Rect2d& b : a.obstacles_px) {
        EXPECT_GE(b.width, 0.0);
        EXPECT_LT(b.x, 1278.0 + 1.0);
      }
      ++files;
    }
    break;  // one sequence is enough
  }
  EXPECT_GT(files, 0);
}

}  // namespace
}  // namespace tidewatch::io
