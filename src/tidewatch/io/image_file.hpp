#pragma once
// Reading an image file so that a damaged one is refused instead of half-decoded.
//
// libjpeg decodes a JPEG cut short (a copy interrupted, a card pulled out) without an error: it prints
// "Premature end of JPEG file" and fills the missing rows with grey, and OpenCV returns that image as if
// it were whole. A stage fed such a frame sees a flat grey band. So the JPEG's structure is walked first:
// marker segments from SOI, each scan's entropy-coded data, up to the EOI marker. Other formats go
// straight to the decoder (libpng, libtiff and the BMP reader fail on a cut file themselves).
#include <opencv2/core.hpp>

#include <string>

namespace tidewatch::io {

/// Why the encoded image in `bytes` is incomplete, or "" when it is whole or not a JPEG. Never reads
/// outside `bytes`; linear in its size.
std::string incomplete_jpeg_reason(const std::string& bytes);

/// Reads and decodes `path` with cv::imdecode `flags`. Returns an empty Mat and sets `problem` (naming the
/// file) when the file cannot be read, is an incomplete JPEG, or does not decode.
cv::Mat read_image_file(const std::string& path, int flags, std::string& problem);

}  // namespace tidewatch::io
