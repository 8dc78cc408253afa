#pragma once
// Underwater Dark Channel Prior depth (paper 000, section II-A, Eq. 5-7).
//
// The fast path never leaves 8 bits until the Gaussian: the per-channel normalisations I_c / A_c of
// Eq. 6 are lookup tables into an 8-bit code that is monotone in I_c / A_c, so the minimum over
// {G, B}, the patch minimum and the median all commute with the code; the depth D = -log t_r of
// Eq. 7 is one more lookup table. Quantisation: one code step is (1 - t_min) / 255 of I / A.
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>

#include "tidewatch/underwater/config.hpp"

namespace tidewatch::underwater {

/// min over {G, B} per pixel (the inner minimum of Eq. 5), CV_8UC1 from CV_8UC3 BGR.
void min_green_blue(const cv::Mat& bgr, cv::Mat& out);

/// J^UDCP of Eq. 5: min over {G, B}, then the patch minimum over Omega (van Herk, size-independent cost).
void udcp_dark_channel(const cv::Mat& bgr, int patch_px, cv::Mat& dark);

/// The global light A (per channel, BGR order) and where it came from.
struct GlobalLight {
  cv::Vec3f A{0, 0, 0};      ///< B, G, R in 8-bit units
  cv::Point location{-1, -1};  ///< pixel used ("brightest"), or -1 for "robust"
  int candidates = 0;          ///< pixels that contributed
  bool valid = false;          ///< false when A_G or A_B < 1 (black frame): the frame cannot be used
  std::string reason;          ///< why not valid
};

/// "brightest" (paper): A = I at the brightest pixel of J^UDCP (ties broken by the larger B+G+R,
/// then raster order). "robust": the mean colour of the brightest `top_fraction` of J^UDCP pixels,
/// ignoring pixels with any channel >= saturation_level. `workspace` (optional) keeps the robust rule's
/// scratch image between calls.
GlobalLight estimate_global_light(const cv::Mat& bgr, const cv::Mat& dark, const UdcpOptions& options,
                                  cv::Mat* workspace = nullptr);

/// Lookup tables of the 8-bit code path for one frame's A and t_min.
struct UdcpTables {
  std::array<uchar, 256> code_green{};  ///< I_G -> code of min(I_G / A_G, 1 - t_min)
  std::array<uchar, 256> code_blue{};   ///< I_B -> code
  std::array<float, 256> depth{};       ///< code -> D = -log t_r, t_r = 1 - code * (1 - t_min) / 255
  std::array<uchar, 256> depth_u8{};    ///< code -> D in units of depth_scale (for the u8 Gaussian)
  float depth_scale = 0;                ///< D per u8 step: -log(t_min) / 255
  float code_step = 0;                  ///< I/A per code step: (1 - t_min) / 255
  /// The codes by arithmetic: code = I >= clamp ? 255 : (I * mul + 2^23) >> 24 (the tables hold the same
  /// values); false when A n_max is below about 1 and the tables come from the division instead.
  bool arithmetic = false;
  std::uint32_t mul_green = 0, mul_blue = 0;
  std::uint32_t clamp_green = 256, clamp_blue = 256;
};
UdcpTables make_udcp_tables(const cv::Vec3f& A, double t_min);

/// How normalised_code computes: the fastest this CPU has (vector permutes with AVX-512 VBMI, else the
/// arithmetic form when the tables allow it, else table lookups), or one of them (tests). Same codes.
enum class CodePath { kFastest, kPermutes, kArithmetic, kTable };

/// Per-pixel code of min_{c in G,B} I_c / A_c (CV_8UC1). A path the CPU or tables cannot take falls back
/// to kTable.
void normalised_code(const cv::Mat& bgr, const UdcpTables& tables, cv::Mat& code, CodePath path = CodePath::kFastest);

/// Transmission t_r (Eq. 6) from a patch-minimum code image (CV_32FC1), for viewers and tests.
void transmission_from_code(const cv::Mat& code, const UdcpTables& tables, cv::Mat& transmission);

}  // namespace tidewatch::underwater
