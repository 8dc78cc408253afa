#include "tidewatch/io/modd2_annotations.hpp"

#include <matio.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>

#include "tidewatch/io/mat5_structure.hpp"

namespace tidewatch::io {

namespace {

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};

std::string dims_text(const matvar_t* v) {
  std::string s;
  for (int i = 0; i < v->rank; ++i) {
    if (i) s += " x ";
    s += std::to_string(v->dims[i]);
  }
  return s.empty() ? "scalar" : s;
}

std::size_t element_count(const matvar_t* v) {
  std::size_t n = 1;
  for (int i = 0; i < v->rank; ++i) n *= v->dims[i];
  return n;
}

template <class T>
double element(const void* data, std::size_t i) {
  return static_cast<double>(static_cast<const T*>(data)[i]);
}

/// Reads a real numeric 2-D field into rows x cols (column-major as MATLAB stores it).
std::vector<double> numeric_matrix(const matvar_t* v, const std::string& where, std::size_t cols, std::size_t& rows) {
  const std::size_t n = element_count(v);
  const bool empty = n == 0;
  if (v->rank != 2) {
    throw AnnotationError(where + ": has " + std::to_string(v->rank) + " dimensions (" + dims_text(v) +
                          "); expected a 2-D N x " + std::to_string(cols) + " matrix");
  }
  if (empty) {
    rows = 0;
    return {};
  }
  if (v->dims[1] != cols) {
    throw AnnotationError(where + ": is " + dims_text(v) + "; expected N x " + std::to_string(cols));
  }
  if (v->isComplex) throw AnnotationError(where + ": is complex; expected real numbers");
  if (v->data == nullptr) throw AnnotationError(where + ": data could not be read (file truncated or corrupt?)");
  rows = v->dims[0];
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    double x = 0.0;
    switch (v->class_type) {
      case MAT_C_DOUBLE: x = element<double>(v->data, i); break;
      case MAT_C_SINGLE: x = element<float>(v->data, i); break;
      case MAT_C_INT8: x = element<std::int8_t>(v->data, i); break;
      case MAT_C_UINT8: x = element<std::uint8_t>(v->data, i); break;
      case MAT_C_INT16: x = element<std::int16_t>(v->data, i); break;
      case MAT_C_UINT16: x = element<std::uint16_t>(v->data, i); break;
      case MAT_C_INT32: x = element<std::int32_t>(v->data, i); break;
      case MAT_C_UINT32: x = element<std::uint32_t>(v->data, i); break;
      case MAT_C_INT64: x = element<std::int64_t>(v->data, i); break;
      case MAT_C_UINT64: x = element<std::uint64_t>(v->data, i); break;
      default: throw AnnotationError(where + ": is not a numeric matrix; expected N x " + std::to_string(cols) + " numbers");
    }
    if (!std::isfinite(x)) {
      throw AnnotationError(where + ": element (" + std::to_string(i % rows + 1) + ", " + std::to_string(i / rows + 1) +
                            ") is not finite");
    }
    out[i] = x;
  }
  return out;
}

const matvar_t* field(matvar_t* s, const char* name, const std::string& path) {
  matvar_t* f = Mat_VarGetStructFieldByName(s, name, 0);
  if (f == nullptr) {
    std::string names;
    const unsigned n = Mat_VarGetNumberOfFields(s);
    char* const* list = Mat_VarGetStructFieldnames(s);
    for (unsigned i = 0; i < n && list; ++i) names += std::string(names.empty() ? "" : ", ") + list[i];
    throw AnnotationError(path + ": struct 'annotations' has no field '" + name + "' (fields: " +
                          (names.empty() ? "none" : names) + ")");
  }
  return f;
}

/// The whole file, checked by mat5_structure_problem before matio reads it (matio allocates what the
/// file's fields say, and reads a file cut inside its last element without complaint).
void check_mat5(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string problem = mat5_structure_problem(bytes);
  if (!problem.empty()) throw AnnotationError(path + ": " + problem);
}

bool is_numeric_class(int c) {
  return c == MAT_C_DOUBLE || c == MAT_C_SINGLE || (c >= MAT_C_INT8 && c <= MAT_C_UINT64);
}

}  // namespace

Modd2Annotation read_modd2_annotation(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw AnnotationError(path + ": annotation file does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw AnnotationError(path + ": is not a regular file");

  // Only level-5 files (MATLAB v5 to v7, what MODD2 ships) are read: their structure is checked first.
  check_mat5(path);
  std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat || Mat_GetVersion(mat.get()) != MAT_FT_MAT5) {
    throw AnnotationError(path + ": not a level-5 MATLAB .mat file (or unreadable)");
  }

  std::unique_ptr<matvar_t, VarFreer> info(Mat_VarReadInfo(mat.get(), "annotations"));
  if (!info) {
    throw AnnotationError(path + ": no variable 'annotations' (expected a struct with fields obstacles, sea_edge)" +
                          " - or the file is truncated");
  }
  if (info->class_type != MAT_C_STRUCT) {
    throw AnnotationError(path + ": variable 'annotations' is not a struct (expected fields obstacles, sea_edge)");
  }
  if (element_count(info.get()) < 1) throw AnnotationError(path + ": struct 'annotations' is empty");

  std::unique_ptr<matvar_t, VarFreer> s(Mat_VarRead(mat.get(), "annotations"));
  if (!s) throw AnnotationError(path + ": variable 'annotations' could not be read (file truncated or corrupt?)");

  Modd2Annotation out;
  const matvar_t* obstacles = field(s.get(), "obstacles", path);
  const matvar_t* sea_edge = field(s.get(), "sea_edge", path);
  for (const auto& [v, name] : {std::pair<const matvar_t*, const char*>{obstacles, "obstacles"},
                                std::pair<const matvar_t*, const char*>{sea_edge, "sea_edge"}}) {
    if (element_count(v) > 0 && !is_numeric_class(v->class_type)) {
      throw AnnotationError(path + ": annotations." + name + " is not a numeric matrix");
    }
  }

  std::size_t rows = 0;
  const std::vector<double> o = numeric_matrix(obstacles, path + ": annotations.obstacles", 4, rows);
  for (std::size_t r = 0; r < rows; ++r) {
    const cv::Rect2d b(o[r], o[r + rows], o[r + 2 * rows], o[r + 3 * rows]);
    if (b.width < 0.0 || b.height < 0.0) {
      throw AnnotationError(path + ": annotations.obstacles row " + std::to_string(r + 1) +
                            " has a negative width or height");
    }
    out.obstacles_px.push_back(b);
  }
  const std::vector<double> e = numeric_matrix(sea_edge, path + ": annotations.sea_edge", 2, rows);
  for (std::size_t r = 0; r < rows; ++r) out.sea_edge_px.emplace_back(e[r], e[r + rows]);
  return out;
}

std::string modd2_annotation_path(const std::string& annotations_root, const std::string& sequence, int frame) {
  if (frame < 0) throw std::invalid_argument("modd2_annotation_path: negative frame " + std::to_string(frame));
  char name[32];
  std::snprintf(name, sizeof name, "%08dL.mat", frame);
  return (std::filesystem::path(annotations_root) / sequence / "ground_truth" / name).string();
}

}  // namespace tidewatch::io
