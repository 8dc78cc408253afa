#pragma once
// Reading an `!!opencv-matrix` from a cv::FileStorage file without trusting its header.
//
// OpenCV's `node >> mat` allocates rows x cols x channels elements as the header says before it looks at
// the data, so a 40-byte file claiming rows: 100000, cols: 100000 costs 80 GB. This reader checks the
// header against the number of values actually present first.
#include <opencv2/core.hpp>

#include <string>

namespace tidewatch::io {

/// The matrix stored at `node`. Throws std::invalid_argument saying what is wrong (not a matrix; rows,
/// cols or dt missing or malformed; rows x cols x channels different from the number of data values;
/// more than `max_elements` values) and cv::Exception only for what OpenCV itself refuses.
cv::Mat read_file_storage_matrix(const cv::FileNode& node, std::size_t max_elements);

}  // namespace tidewatch::io
