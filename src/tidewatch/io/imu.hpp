#pragma once
// Per-frame IMU attitude files (MODD2 `imu/%08d.txt`) and the attitude convention of tidewatch.
//
// File format: text; blank lines and lines starting with '#' are skipped; the FIRST line holding numbers
// is used. Numbers are separated by whitespace, ',' or ';'. ImuFormat::columns names what each number is
// (roll, pitch, yaw, or skip/_ for a column to ignore, e.g. a time stamp); extra trailing numbers are
// ignored; roll and pitch are required, yaw optional. Units: "deg" or "rad".
//
// Attitude convention (aerospace, vessel body frame FRD: x forward/bow, y starboard/right, z down):
//   roll  phi   : rotation about x, positive = starboard side goes down (in the image of a forward
//                 camera the horizon's right end rises);
//   pitch theta : rotation about y, positive = bow up (horizon moves down in the image);
//   yaw   psi   : rotation about z, positive = turning to starboard.
//   R_world_from_body = Rz(psi) * Ry(theta) * Rx(phi), world = local level frame (north-east-down-like).
// Gravity (the "down" direction) in the body frame: (-sin theta, sin phi cos theta, cos phi cos theta).
//
// Default camera mounting (camera_from_body below): camera x = body y (right), camera y = body z (down),
// camera z = body x (forward), i.e. a level camera looking over the bow. The water plane in the camera
// frame is { X : down_c . X = h } with down_c = R_camera_from_body * down_body and h the camera height.
#include <Eigen/Dense>

#include <optional>
#include <stdexcept>
#include <string>

#include "tidewatch/core/params.hpp"

namespace tidewatch::io {

class ImuError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ImuSample {
  double roll_rad = 0.0;   ///< phi, see the convention above
  double pitch_rad = 0.0;  ///< theta
  double yaw_rad = 0.0;    ///< psi; meaningful only when has_yaw
  bool has_yaw = false;
};

struct ImuFormat {
  /// Comma-separated column names in file order: roll, pitch, yaw, skip (or _). E.g. "time,roll,pitch".
  std::string columns = "roll,pitch,yaw";
  /// "deg" or "rad".
  std::string units = "deg";

  void describe(ParamList& list);
  /// Throws ConfigError when columns/units are unusable (unknown name, duplicates, no roll or pitch).
  void validate() const;
};

/// Reads one attitude file. Throws ImuError naming the file (missing, no numbers, too few columns,
/// non-numeric token, non-finite value, |roll| or |pitch| above 90 degrees).
ImuSample read_imu_file(const std::string& path, const ImuFormat& format = {});
/// Parses the text of a file; `source` names it in messages.
ImuSample parse_imu_text(const std::string& text, const ImuFormat& format, const std::string& source);
/// Writes "roll pitch yaw" in `units` with a comment header (the synthetic stream uses it).
void write_imu_file(const std::string& path, const ImuSample& sample, const std::string& units = "deg");

/// R_world_from_body = Rz(yaw) Ry(pitch) Rx(roll) (yaw 0 when !has_yaw).
Eigen::Matrix3d world_from_body(const ImuSample& sample);
/// Unit gravity direction ("down") in the body frame from roll and pitch.
Eigen::Vector3d down_in_body(double roll_rad, double pitch_rad);
/// The default mounting: camera x = body y, camera y = body z, camera z = body x.
Eigen::Matrix3d default_camera_from_body();
/// Unit "down" in the camera frame: camera_from_body * down_in_body(roll, pitch).
Eigen::Vector3d down_in_camera(const ImuSample& sample,
                               const Eigen::Matrix3d& camera_from_body = default_camera_from_body());

}  // namespace tidewatch::io
