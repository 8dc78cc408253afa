#pragma once
// Reader for the MODD2 per-frame ground truth (`annotationsV2_rectified/<seq>/ground_truth/%08dL.mat`):
// a MATLAB struct `annotations` with fields `obstacles` (N x 4 [x y w h], px, possibly empty) and
// `sea_edge` (N x 2 [x y], px, the annotated sea-edge polyline), read with libmatio.
//
// Coordinates are returned exactly as stored. (MATLAB-made annotations may be 1-based; the paper
// does not say, and a 1 px shift does not change IoU-based matching noticeably.)
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace tidewatch::io {

/// Any problem with an annotation file; the message names the file, the variable or field, what
/// was found and what was expected.
class AnnotationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Modd2Annotation {
  std::vector<cv::Rect2d> obstacles_px;   ///< [x y w h] rows
  std::vector<cv::Point2d> sea_edge_px;   ///< [x y] rows, in file order
};

/// Reads one annotation file. Accepts any real numeric MATLAB class (double, single, integers);
/// an empty `obstacles` or `sea_edge` (0 x 0, 0 x 4, ...) gives an empty vector.
/// Throws AnnotationError: missing file, not a .mat file, no struct `annotations`, missing field,
/// wrong shape (obstacles must be N x 4, sea_edge N x 2), non-numeric or complex data, non-finite
/// values, negative box sizes, truncated or unreadable data, a file that is not level-5 or whose structure
/// does not hold up (mat5_structure.hpp: checked before matio reads it, so memory is bounded by the file).
Modd2Annotation read_modd2_annotation(const std::string& path);

/// `<annotations_root>/<sequence>/ground_truth/%08dL.mat`, e.g. root = ".../annotationsV2_rectified".
std::string modd2_annotation_path(const std::string& annotations_root, const std::string& sequence, int frame);

}  // namespace tidewatch::io
