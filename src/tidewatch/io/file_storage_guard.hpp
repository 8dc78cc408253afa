#pragma once
// Reading cv::FileStorage text without trusting it.
//
// OpenCV 4.6's parser loops forever or crashes on some malformed text (YAML files of 54 and 118 bytes
// made it loop, an XML file with a NUL byte made it crash). So no NUL byte is let through, and YAML is
// parsed with yaml-cpp and handed to OpenCV only as OpenCV's own writer puts it.
// OpenCV's `node >> mat` allocates rows x cols x channels elements as the header says before it looks at
// the data, so a 40-byte file claiming rows: 100000, cols: 100000 costs 80 GB. This reader checks the
// header against the number of values actually present first.
#include <opencv2/core.hpp>

#include <string>

namespace tidewatch::io {

/// The text to give OpenCV's parser for `text`: YAML ("%YAML" first) is parsed with yaml-cpp and
/// written again by OpenCV's own writer (which its parser reads reliably); other text (XML, JSON) is
/// returned as it is. Throws std::invalid_argument for a NUL byte, YAML that is not well-formed or not a
/// mapping of named fields, or nesting deeper than 16.
std::string checked_file_storage_text(const std::string& text);

/// The matrix stored at `node`. Throws std::invalid_argument saying what is wrong (not a matrix; rows,
/// cols or dt missing or malformed; rows x cols x channels different from the number of data values;
/// more than `max_elements` values) and cv::Exception only for what OpenCV itself refuses.
cv::Mat read_file_storage_matrix(const cv::FileNode& node, std::size_t max_elements);

}  // namespace tidewatch::io
