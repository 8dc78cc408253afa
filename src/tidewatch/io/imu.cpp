#include "tidewatch/io/imu.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

namespace tidewatch::io {
namespace {

constexpr double kPi = 3.14159265358979323846;

enum class Column { kRoll, kPitch, kYaw, kSkip };

std::vector<Column> parse_columns(const std::string& text) {
  std::vector<Column> out;
  std::string name;
  std::stringstream ss(text);
  bool roll = false, pitch = false, yaw = false;
  while (std::getline(ss, name, ',')) {
    const auto b = name.find_first_not_of(" \t");
    const auto e = name.find_last_not_of(" \t");
    name = b == std::string::npos ? "" : name.substr(b, e - b + 1);
    const auto dup = [&](bool& seen) {
      if (seen) throw ConfigError("imu.columns = '" + text + "': column '" + name + "' appears twice");
      seen = true;
    };
    if (name == "roll") {
      dup(roll);
      out.push_back(Column::kRoll);
    } else if (name == "pitch") {
      dup(pitch);
      out.push_back(Column::kPitch);
    } else if (name == "yaw") {
      dup(yaw);
      out.push_back(Column::kYaw);
    } else if (name == "skip" || name == "_") {
      out.push_back(Column::kSkip);
    } else {
      throw ConfigError("imu.columns = '" + text + "': unknown column '" + name +
                        "' (expected roll, pitch, yaw, skip or _, comma separated)");
    }
  }
  if (!roll || !pitch) {
    throw ConfigError("imu.columns = '" + text + "': roll and pitch are required");
  }
  return out;
}

bool split_numbers(const std::string& line, std::vector<std::string>& tokens) {
  tokens.clear();
  std::string cur;
  for (char ch : line) {
    if (ch == ' ' || ch == '\t' || ch == ',' || ch == ';' || ch == '\r') {
      if (!cur.empty()) tokens.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) tokens.push_back(cur);
  return !tokens.empty();
}

}  // namespace

void ImuFormat::describe(ParamList& list) {
  list.add("columns", &columns, {}, "IMU file columns in order: roll, pitch, yaw, skip (comma separated)");
  list.add("units", &units, {"deg", "rad"}, "units of the IMU angles");
}

void ImuFormat::validate() const {
  parse_columns(columns);
  if (units != "deg" && units != "rad") {
    throw ConfigError("imu.units = '" + units + "': expected deg or rad");
  }
}

ImuSample parse_imu_text(const std::string& text, const ImuFormat& format, const std::string& source) {
  format.validate();
  const std::vector<Column> columns = parse_columns(format.columns);
  const double scale = format.units == "deg" ? kPi / 180.0 : 1.0;
  std::stringstream ss(text);
  std::string line;
  std::vector<std::string> tokens;
  int line_no = 0;
  while (std::getline(ss, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    split_numbers(line, tokens);
    for (std::size_t i = 0; i < tokens.size() && i < columns.size(); ++i) {
      char* end = nullptr;
      std::strtod(tokens[i].c_str(), &end);
      if (end == tokens[i].c_str() || *end != '\0') {
        throw ImuError(source + ":" + std::to_string(line_no) + ": column " + std::to_string(i + 1) + " '" +
                       tokens[i] + "' is not a number (columns " + format.columns + ")");
      }
    }
    if (tokens.size() < columns.size()) {
      throw ImuError(source + ":" + std::to_string(line_no) + ": " + std::to_string(tokens.size()) +
                     " values, expected at least " + std::to_string(columns.size()) + " (columns " +
                     format.columns + ")");
    }
    ImuSample s;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (columns[i] == Column::kSkip) continue;
      const std::string& tok = tokens[i];
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0' || errno == ERANGE) {
        throw ImuError(source + ":" + std::to_string(line_no) + ": column " + std::to_string(i + 1) + " '" + tok +
                       "' is not a number");
      }
      if (!std::isfinite(v)) {
        throw ImuError(source + ":" + std::to_string(line_no) + ": column " + std::to_string(i + 1) +
                       " is not finite ('" + tok + "')");
      }
      const double rad = v * scale;
      const char* name = columns[i] == Column::kRoll ? "roll" : columns[i] == Column::kPitch ? "pitch" : "yaw";
      if (columns[i] != Column::kYaw && std::abs(rad) > kPi / 2) {
        throw ImuError(source + ":" + std::to_string(line_no) + ": " + name + " = " + tok + " " + format.units +
                       " is beyond 90 degrees (wrong imu.units or imu.columns?)");
      }
      if (columns[i] == Column::kRoll) s.roll_rad = rad;
      if (columns[i] == Column::kPitch) s.pitch_rad = rad;
      if (columns[i] == Column::kYaw) {
        s.yaw_rad = rad;
        s.has_yaw = true;
      }
    }
    return s;
  }
  throw ImuError(source + ": no line with numbers (expected " + format.columns + " in " + format.units + ")");
}

ImuSample read_imu_file(const std::string& path, const ImuFormat& format) {
  std::ifstream in(path);
  if (!in) throw ImuError(path + ": cannot open IMU file (missing or unreadable)");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_imu_text(ss.str(), format, path);
}

void write_imu_file(const std::string& path, const ImuSample& s, const std::string& units) {
  if (units != "deg" && units != "rad") throw ImuError(path + ": units '" + units + "', expected deg or rad");
  const double k = units == "deg" ? 180.0 / kPi : 1.0;
  std::ofstream out(path);
  if (!out) throw ImuError(path + ": cannot write IMU file");
  out.precision(9);
  out << "# roll pitch yaw [" << units << "] (tidewatch convention: roll + = starboard down, pitch + = bow up)\n";
  out << s.roll_rad * k << " " << s.pitch_rad * k << " " << (s.has_yaw ? s.yaw_rad : 0.0) * k << "\n";
  if (!out) throw ImuError(path + ": write failed");
}

Eigen::Matrix3d world_from_body(const ImuSample& s) {
  const double yaw = s.has_yaw ? s.yaw_rad : 0.0;
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(s.pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(s.roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d down_in_body(double roll_rad, double pitch_rad) {
  return {-std::sin(pitch_rad), std::sin(roll_rad) * std::cos(pitch_rad), std::cos(roll_rad) * std::cos(pitch_rad)};
}

Eigen::Matrix3d default_camera_from_body() {
  Eigen::Matrix3d P;
  P << 0, 1, 0,  //
      0, 0, 1,   //
      1, 0, 0;
  return P;
}

Eigen::Vector3d down_in_camera(const ImuSample& s, const Eigen::Matrix3d& camera_from_body) {
  return (camera_from_body * down_in_body(s.roll_rad, s.pitch_rad)).normalized();
}

}  // namespace tidewatch::io
