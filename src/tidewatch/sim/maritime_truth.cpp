#include "tidewatch/sim/maritime_truth.hpp"

#include <climits>
#include <cmath>
#include <fstream>
#include <sstream>

namespace tidewatch::sim {
namespace {

using nlohmann::json;

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json box(const cv::Rect2d& b) { return json::array({b.x, b.y, b.width, b.height}); }

struct Reader {
  const std::string& source;

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw TruthError(source + ": " + where + ": " + what);
  }
  const json& field(const json& obj, const char* name, const std::string& where) const {
    if (!obj.is_object()) fail(where, "expected a JSON object");
    const auto it = obj.find(name);
    if (it == obj.end()) fail(where, std::string("field '") + name + "' is missing");
    return *it;
  }
  double number(const json& obj, const char* name, const std::string& where) const {
    const json& v = field(obj, name, where);
    if (!v.is_number()) fail(where + "." + name, "expected a number, got " + std::string(v.type_name()));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(where + "." + name, "not finite");
    return d;
  }
  /// An integer field in [lo, hi] (an integer that does not fit an int would otherwise wrap).
  long long integer(const json& obj, const char* name, const std::string& where, long long lo, long long hi) const {
    const json& v = field(obj, name, where);
    if (!v.is_number_integer()) fail(where + "." + name, "expected an integer");
    if (v.is_number_unsigned() ? v.get<unsigned long long>() > static_cast<unsigned long long>(hi)
                               : v.get<long long>() < lo || v.get<long long>() > hi) {
      fail(where + "." + name, v.dump() + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return v.get<long long>();
  }
  std::vector<double> numbers(const json& v, std::size_t n, const std::string& where) const {
    if (!v.is_array() || v.size() != n) fail(where, "expected an array of " + std::to_string(n) + " numbers");
    std::vector<double> out;
    for (const auto& x : v) {
      if (!x.is_number()) fail(where, "expected numbers, got " + std::string(x.type_name()));
      out.push_back(x.get<double>());
      if (!std::isfinite(out.back())) fail(where, "not finite");
    }
    return out;
  }
  Eigen::Vector3d vector3(const json& obj, const char* name, const std::string& where) const {
    const auto v = numbers(field(obj, name, where), 3, where + "." + name);
    return {v[0], v[1], v[2]};
  }
  cv::Rect2d rect(const json& v, const std::string& where) const {
    const auto b = numbers(v, 4, where + " [x, y, width, height]");
    if (b[2] < 0 || b[3] < 0) fail(where, "negative box width or height");
    return {b[0], b[1], b[2], b[3]};
  }
};

}  // namespace

nlohmann::json truth_to_json(const MaritimeFrameTruth& t) {
  json j;
  j["index"] = t.index;
  j["time_s"] = t.time_s;
  j["roll_rad"] = t.roll_rad;
  j["pitch_rad"] = t.pitch_rad;
  j["yaw_rad"] = t.yaw_rad;
  j["camera_height_m"] = t.camera_height_m;
  j["water_plane"] = {{"normal", vec3(t.water_normal)}, {"offset_m", t.water_offset_m}};
  json obstacles = json::array();
  for (const auto& o : t.obstacles) {
    obstacles.push_back({{"id", o.id},
                         {"kind", o.kind},
                         {"centre_m", vec3(o.centre_m)},
                         {"size_m", vec3(o.size_m)},
                         {"box_px", box(o.box_px)},
                         {"distance_m", o.distance_m},
                         {"nearest_m", o.nearest_m},
                         {"moving", o.moving},
                         {"truncated", o.truncated}});
    if (o.visible_fraction >= 0) {
      obstacles.back()["visible_fraction"] = o.visible_fraction;
      obstacles.back()["silhouette_px"] = o.silhouette_px;
      if (!o.visible_box_px.empty()) obstacles.back()["visible_box_px"] = box(o.visible_box_px);
    }
  }
  j["obstacles"] = obstacles;
  json distractors = json::array();
  for (std::size_t i = 0; i < t.distractor_boxes.size(); ++i) {
    distractors.push_back({{"kind", i < t.distractor_kinds.size() ? t.distractor_kinds[i] : "glint"},
                           {"box_px", box(t.distractor_boxes[i])}});
  }
  j["distractors"] = distractors;
  json edge = json::array();
  for (const auto& p : t.sea_edge) edge.push_back(json::array({p.x, p.y}));
  j["sea_edge"] = edge;
  return j;
}

MaritimeFrameTruth truth_from_json(const nlohmann::json& j, const std::string& source) {
  const Reader r{source};
  MaritimeFrameTruth t;
  t.index = static_cast<int>(r.integer(j, "index", "frame", 0, INT_MAX));
  t.time_s = r.number(j, "time_s", "frame");
  t.roll_rad = r.number(j, "roll_rad", "frame");
  t.pitch_rad = r.number(j, "pitch_rad", "frame");
  t.yaw_rad = r.number(j, "yaw_rad", "frame");
  t.camera_height_m = r.number(j, "camera_height_m", "frame");
  const json& plane = r.field(j, "water_plane", "frame");
  t.water_normal = r.vector3(plane, "normal", "water_plane");
  t.water_offset_m = r.number(plane, "offset_m", "water_plane");
  const json& obstacles = r.field(j, "obstacles", "frame");
  if (!obstacles.is_array()) r.fail("obstacles", "expected an array");
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const std::string where = "obstacles[" + std::to_string(i) + "]";
    const json& o = obstacles[i];
    MaritimeObstacleTruth ot;
    ot.id = static_cast<int>(r.integer(o, "id", where, INT_MIN, INT_MAX));
    const json& kind = r.field(o, "kind", where);
    if (!kind.is_string()) r.fail(where + ".kind", "expected a string");
    ot.kind = kind.get<std::string>();
    ot.centre_m = r.vector3(o, "centre_m", where);
    ot.size_m = r.vector3(o, "size_m", where);
    ot.box_px = r.rect(r.field(o, "box_px", where), where + ".box_px");
    ot.distance_m = r.number(o, "distance_m", where);
    ot.nearest_m = r.number(o, "nearest_m", where);
    const json& moving = r.field(o, "moving", where);
    if (!moving.is_boolean()) r.fail(where + ".moving", "expected true or false");
    ot.moving = moving.get<bool>();
    const auto tr = o.find("truncated");
    if (tr != o.end()) {
      if (!tr->is_boolean()) r.fail(where + ".truncated", "expected true or false");
      ot.truncated = tr->get<bool>();
    }
    if (o.find("visible_fraction") != o.end()) {
      ot.visible_fraction = r.number(o, "visible_fraction", where);
      if (ot.visible_fraction < 0 || ot.visible_fraction > 1) r.fail(where + ".visible_fraction", "expected 0..1");
      ot.silhouette_px = static_cast<long>(r.integer(o, "silhouette_px", where, -1, LLONG_MAX));
      if (o.find("visible_box_px") != o.end()) {
        ot.visible_box_px = r.rect(r.field(o, "visible_box_px", where), where + ".visible_box_px");
      }
    }
    t.obstacles.push_back(ot);
  }
  const json& distractors = r.field(j, "distractors", "frame");
  if (!distractors.is_array()) r.fail("distractors", "expected an array");
  for (std::size_t i = 0; i < distractors.size(); ++i) {
    const std::string where = "distractors[" + std::to_string(i) + "]";
    const json& kind = r.field(distractors[i], "kind", where);
    if (!kind.is_string()) r.fail(where + ".kind", "expected a string");
    t.distractor_kinds.push_back(kind.get<std::string>());
    t.distractor_boxes.push_back(r.rect(r.field(distractors[i], "box_px", where), where + ".box_px"));
  }
  const json& edge = r.field(j, "sea_edge", "frame");
  if (!edge.is_array()) r.fail("sea_edge", "expected an array of [x, y]");
  for (std::size_t i = 0; i < edge.size(); ++i) {
    const auto p = r.numbers(edge[i], 2, "sea_edge[" + std::to_string(i) + "]");
    t.sea_edge.emplace_back(p[0], p[1]);
  }
  return t;
}

void write_maritime_truth(const std::string& path, const MaritimeFrameTruth& truth) {
  std::ofstream out(path);
  if (!out) throw TruthError(path + ": cannot write ground-truth file");
  out << truth_to_json(truth).dump(1) << "\n";
  if (!out) throw TruthError(path + ": write failed");
}

MaritimeFrameTruth read_maritime_truth(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw TruthError(path + ": cannot open ground-truth file (missing or unreadable)");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_maritime_truth(ss.str(), path);
}

MaritimeFrameTruth parse_maritime_truth(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw TruthError(source + ": invalid JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  } catch (const nlohmann::json::exception& e) {  // e.g. a number too large for a double
    throw TruthError(source + ": invalid JSON: " + e.what());
  }
  return truth_from_json(j, source);
}

}  // namespace tidewatch::sim
