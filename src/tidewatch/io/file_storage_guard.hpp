#pragma once
// Reading cv::FileStorage text without trusting it.
//
// OpenCV 4.6's parser can loop forever or crash on some malformed text (a 54-byte model file made it
// loop, an XML file with a NUL byte made it crash), so text is checked first: no NUL bytes, and YAML
// must parse with yaml-cpp as a mapping of named fields, without a line of four dashes.
// OpenCV's `node >> mat` allocates rows x cols x channels elements as the header says before it looks at
// the data, so a 40-byte file claiming rows: 100000, cols: 100000 costs 80 GB. This reader checks the
// header against the number of values actually present first.
#include <opencv2/core.hpp>

#include <string>

namespace tidewatch::io {

/// Throws std::invalid_argument when `text` holds a NUL byte, or starts with "%YAML" but is not
/// well-formed YAML whose top level is a mapping, or has a line starting with four dashes (both inputs
/// that crash or hang OpenCV 4.6's parser). Other well-formed text (XML, JSON) is left to OpenCV.
void check_file_storage_yaml(const std::string& text);

/// The matrix stored at `node`. Throws std::invalid_argument saying what is wrong (not a matrix; rows,
/// cols or dt missing or malformed; rows x cols x channels different from the number of data values;
/// more than `max_elements` values) and cv::Exception only for what OpenCV itself refuses.
cv::Mat read_file_storage_matrix(const cv::FileNode& node, std::size_t max_elements);

}  // namespace tidewatch::io
