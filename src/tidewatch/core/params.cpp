#include "tidewatch/core/params.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <vector>

namespace tidewatch {
namespace {

std::string format_number(double v) {
  std::ostringstream os;
  os << std::setprecision(10) << v;
  return os.str();
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

bool parse_double(const std::string& text, double& out) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  out = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && std::isfinite(out);
}

[[noreturn]] void fail(const Param& p, const std::string& text, const std::string& source,
                       const std::string& what) {
  throw ConfigError(source + ": " + p.key + " = '" + text + "': " + what + " (expected " +
                    p.range_text() + ")");
}

std::vector<std::string> split_list(const std::string& text) {
  std::string t = trim(text);
  if (!t.empty() && t.front() == '[' && t.back() == ']') t = t.substr(1, t.size() - 2);
  std::vector<std::string> out;
  std::stringstream ss(t);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!trim(item).empty()) out.push_back(trim(item));
  }
  return out;
}

/// Deeper nesting than any config has is refused (aliases can also make a mapping contain itself).
constexpr int kMaxYamlDepth = 16;

std::string line_of(const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? "line " + std::to_string(m.line + 1) : "?";
}

/// An included file larger than this is refused (a config file is a few kilobytes).
constexpr std::uintmax_t kMaxIncludeBytes = 1 << 20;

/// Where a YAML mapping being flattened comes from: its name in messages, the directory `!include` paths
/// are relative to, and the files being read (outermost first), against cyclic includes.
struct YamlSource {
  std::string name;
  std::filesystem::path dir;
  std::vector<std::filesystem::path>* reading;
};

/// A value of the flattened mapping and the file it was read from.
struct FlatValue {
  YAML::Node node;
  std::string source;
};
using FlatMap = std::map<std::string, FlatValue>;

void flatten(const YAML::Node& node, const std::string& prefix, FlatMap& out,
             const YamlSource& source, int depth = 0);

/// `key: !include FILE`: the mapping of FILE (relative to the including file's directory) becomes the
/// section `key`, as if written there. Errors name the including file, its line and the included path.
void flatten_include(const YAML::Node& value, const std::string& key, FlatMap& out,
                     const YamlSource& source, int depth) {
  namespace fs = std::filesystem;
  const std::string where = source.name + ": " + line_of(value) + ": '" + key + ": !include";
  if (!value.IsScalar() || value.as<std::string>().empty()) {
    throw ConfigError(where + "' expects a file name");
  }
  const std::string name = value.as<std::string>();
  const fs::path path = fs::path(name).is_absolute() ? fs::path(name) : source.dir / name;
  const std::string what = where + " " + name + "': " + path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw ConfigError(what + " does not exist or is not a regular file");
  if (fs::file_size(path, ec) > kMaxIncludeBytes) throw ConfigError(what + " is larger than 1 MiB");
  const fs::path canonical = fs::weakly_canonical(path, ec);
  for (const fs::path& being_read : *source.reading) {
    if (being_read == canonical) throw ConfigError(what + " is already being read (cyclic include)");
  }
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  if (!in || in.bad()) throw ConfigError(what + " cannot be read");
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw ConfigError(path.string() + " (included by " + source.name + "): not valid YAML: " + e.what());
  }
  source.reading->push_back(canonical);
  flatten(root, key, out, {path.string(), path.parent_path(), source.reading}, depth + 1);
  source.reading->pop_back();
}

/// Nested mappings become dotted keys. A key given twice in one mapping, or twice through nesting and
/// a dotted spelling ("udcp: {a: 1}" and "udcp.a: 2"), or through an included file and the includer, is
/// an error: with the last one winning silently, a typo in a long file would go unnoticed.
void flatten(const YAML::Node& node, const std::string& prefix, FlatMap& out,
             const YamlSource& source, int depth) {
  if (!node.IsMap()) throw ConfigError(source.name + ": expected a mapping at '" + prefix + "'");
  if (depth > kMaxYamlDepth) throw ConfigError(source.name + ": '" + prefix + "' is nested too deeply");
  std::map<std::string, YAML::Node> here;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) {
      throw ConfigError(source.name + ": " + line_of(kv.first) + ": a key must be a plain name" +
                        (prefix.empty() ? std::string() : " (in '" + prefix + "')"));
    }
    const std::string name = kv.first.as<std::string>();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    const auto seen = here.emplace(name, kv.first);
    if (!seen.second) {
      throw ConfigError(source.name + ": key '" + key + "' appears twice (" + line_of(seen.first->second) + " and " +
                        line_of(kv.first) + ")");
    }
    if (kv.second.Tag() == "!include") {
      flatten_include(kv.second, key, out, source, depth);
    } else if (kv.second.IsMap()) {
      flatten(kv.second, key, out, source, depth + 1);
    } else if (!out.emplace(key, FlatValue{kv.second, source.name}).second) {
      throw ConfigError(source.name + ": key '" + key + "' is given twice (" + line_of(kv.first) + ")");
    }
  }
}

}  // namespace

std::string Param::range_text() const {
  if (std::holds_alternative<bool*>(value)) return "true or false";
  if (std::holds_alternative<std::string*>(value)) {
    std::string s = "one of:";
    for (const auto& c : choices) s += " " + c;
    return s;
  }
  if (std::holds_alternative<int*>(value)) {
    return "an integer in [" + format_number(min) + ", " + format_number(max) + "]";
  }
  if (std::holds_alternative<std::vector<double>*>(value)) {
    return "a list of " + std::to_string(min_size) + ".." + std::to_string(max_size) +
           " numbers each in [" + format_number(min) + ", " + format_number(max) + "]";
  }
  return "a number in [" + format_number(min) + ", " + format_number(max) + "]";
}

std::string Param::value_text() const {
  struct V {
    std::string operator()(double* v) const { return format_number(*v); }
    std::string operator()(int* v) const { return std::to_string(*v); }
    std::string operator()(bool* v) const { return *v ? "true" : "false"; }
    std::string operator()(std::string* v) const { return *v; }
    std::string operator()(std::vector<double>* v) const {
      std::string s = "[";
      for (std::size_t i = 0; i < v->size(); ++i) s += (i ? ", " : "") + format_number((*v)[i]);
      return s + "]";
    }
  };
  return std::visit(V{}, value);
}

void ParamList::add(std::string key, double* v, double lo, double hi, std::string unit, std::string doc) {
  Param p{prefix + key, std::move(unit), std::move(doc), v, 0.0, 0.0, {}, 0, 0};
  p.min = lo;
  p.max = hi;
  params_.push_back(std::move(p));
}
void ParamList::add(std::string key, int* v, int lo, int hi, std::string unit, std::string doc) {
  Param p{prefix + key, std::move(unit), std::move(doc), v, 0.0, 0.0, {}, 0, 0};
  p.min = lo;
  p.max = hi;
  params_.push_back(std::move(p));
}
void ParamList::add(std::string key, bool* v, std::string doc) {
  Param p{prefix + key, "", std::move(doc), v, 0.0, 0.0, {}, 0, 0};
  params_.push_back(std::move(p));
}
void ParamList::add(std::string key, std::string* v, std::vector<std::string> choices, std::string doc) {
  Param p{prefix + key, "", std::move(doc), v, 0.0, 0.0, {}, 0, 0};
  p.choices = std::move(choices);
  params_.push_back(std::move(p));
}
void ParamList::add(std::string key, std::vector<double>* v, double lo, double hi, std::size_t min_size,
                    std::size_t max_size, std::string unit, std::string doc) {
  Param p{prefix + key, std::move(unit), std::move(doc), v, 0.0, 0.0, {}, 0, 0};
  p.min = lo;
  p.max = hi;
  p.min_size = min_size;
  p.max_size = max_size;
  params_.push_back(std::move(p));
}

const Param* ParamList::find(const std::string& key) const {
  for (const auto& p : params_) {
    if (p.key == key) return &p;
  }
  return nullptr;
}

void ParamList::set(const std::string& key, const std::string& raw, const std::string& source) {
  const Param* p = find(key);
  if (!p) {
    // A section given a value ("udcp: 5"), or a value given a section ("udcp.patch_size_px.x: 1").
    std::string section_keys;
    for (const auto& q : params_) {
      if (q.key.size() > key.size() && q.key.compare(0, key.size(), key) == 0 && q.key[key.size()] == '.') {
        section_keys += (section_keys.empty() ? "" : ", ") + q.key;
      }
    }
    if (!section_keys.empty()) {
      throw ConfigError(source + ": '" + key + "' is a section, not a value (given '" + trim(raw) +
                        "'): expected a mapping of its keys: " + section_keys);
    }
    for (auto dot = key.rfind('.'); dot != std::string::npos && dot > 0; dot = key.rfind('.', dot - 1)) {
      if (const Param* leaf = find(key.substr(0, dot))) {
        throw ConfigError(source + ": '" + leaf->key + "' is a value (" + leaf->range_text() +
                          "), not a section holding '" + key.substr(dot + 1) + "'");
      }
    }
    std::string near;
    const auto dot = key.find('.');
    for (const auto& q : params_) {
      if (dot != std::string::npos && q.key.compare(0, dot + 1, key, 0, dot + 1) == 0) {
        near += (near.empty() ? "" : ", ") + q.key;
      }
    }
    throw ConfigError(source + ": unknown key '" + key + "'" +
                      (near.empty() ? std::string(" (see `tidewatch config --dump`)")
                                    : " (keys in that section: " + near + ")"));
  }
  const std::string text = trim(raw);
  if (auto* d = std::get_if<double*>(&p->value)) {
    double v = 0;
    if (!parse_double(text, v)) fail(*p, text, source, "not a finite number");
    if (v < p->min || v > p->max) fail(*p, text, source, "out of range");
    **d = v;
  } else if (auto* i = std::get_if<int*>(&p->value)) {
    double v = 0;
    if (!parse_double(text, v) || std::floor(v) != v) fail(*p, text, source, "not an integer");
    if (v < p->min || v > p->max) fail(*p, text, source, "out of range");
    **i = static_cast<int>(v);
  } else if (auto* b = std::get_if<bool*>(&p->value)) {
    if (text == "true" || text == "1" || text == "yes" || text == "on") {
      **b = true;
    } else if (text == "false" || text == "0" || text == "no" || text == "off") {
      **b = false;
    } else {
      fail(*p, text, source, "not a boolean");
    }
  } else if (auto* s = std::get_if<std::string*>(&p->value)) {
    bool ok = p->choices.empty();
    for (const auto& c : p->choices) ok = ok || c == text;
    if (!ok) fail(*p, text, source, "not an allowed value");
    **s = text;
  } else if (auto* l = std::get_if<std::vector<double>*>(&p->value)) {
    std::vector<double> out;
    for (const auto& item : split_list(text)) {
      double v = 0;
      if (!parse_double(item, v)) fail(*p, text, source, "element '" + item + "' is not a number");
      if (v < p->min || v > p->max) fail(*p, text, source, "element " + item + " out of range");
      out.push_back(v);
    }
    if (out.size() < p->min_size || out.size() > p->max_size) {
      fail(*p, text, source, "wrong number of elements (" + std::to_string(out.size()) + ")");
    }
    **l = out;
  }
}

void ParamList::set_assignment(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set '" + assignment + "': expected key=value");
  }
  set(trim(assignment.substr(0, eq)), assignment.substr(eq + 1), "--set");
}

void ParamList::load_yaml_text(const std::string& text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source_name + ": not valid YAML: " + e.what());
  }
  if (root.IsNull()) return;  // an empty file changes nothing
  FlatMap flat;
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<fs::path> reading;
  if (fs::is_regular_file(source_name, ec)) reading.push_back(fs::weakly_canonical(source_name, ec));
  flatten(root, "", flat, {source_name, fs::path(source_name).parent_path(), &reading});
  for (const auto& [key, flat_value] : flat) {
    const YAML::Node& node = flat_value.node;
    std::string value;
    if (node.IsSequence()) {
      for (std::size_t i = 0; i < node.size(); ++i) {
        if (!node[i].IsScalar()) throw ConfigError(flat_value.source + ": " + key + ": nested lists not allowed");
        value += (i ? "," : "") + node[i].as<std::string>();
      }
    } else if (node.IsScalar()) {
      value = node.as<std::string>();
    } else {
      throw ConfigError(flat_value.source + ": " + key + ": expected a value");
    }
    set(key, value, flat_value.source);
  }
}

void ParamList::load_yaml_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ConfigError(path + ": is a directory; expected a YAML config file (see `tidewatch config --dump`)");
  }
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open config file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ConfigError(path + ": cannot read config file");
  load_yaml_text(ss.str(), path);
}

void ParamList::validate() const {
  for (const auto& p : params_) {
    const auto out_of_range = [&](double v) { return !std::isfinite(v) || v < p.min || v > p.max; };
    bool bad = false;
    if (auto* d = std::get_if<double*>(&p.value)) bad = out_of_range(**d);
    if (auto* i = std::get_if<int*>(&p.value)) bad = out_of_range(**i);
    if (auto* s = std::get_if<std::string*>(&p.value)) {
      bad = !p.choices.empty();
      for (const auto& c : p.choices) bad = bad && c != **s;
    }
    if (auto* l = std::get_if<std::vector<double>*>(&p.value)) {
      bad = (*l)->size() < p.min_size || (*l)->size() > p.max_size;
      for (double v : **l) bad = bad || out_of_range(v);
    }
    if (bad) fail(p, p.value_text(), "config", "invalid value");
  }
}

std::string ParamList::dump_yaml() const {
  std::ostringstream os;
  std::vector<std::string> open;  // currently open section path
  for (const auto& p : params_) {
    std::vector<std::string> parts;
    std::stringstream ss(p.key);
    std::string part;
    while (std::getline(ss, part, '.')) parts.push_back(part);
    const std::string leaf = parts.back();
    parts.pop_back();
    std::size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common]) ++common;
    open.resize(common);
    for (std::size_t i = common; i < parts.size(); ++i) {
      os << std::string(2 * i, ' ') << parts[i] << ":\n";
      open.push_back(parts[i]);
    }
    const std::string indent(2 * parts.size(), ' ');
    os << indent << leaf << ": " << p.value_text() << "  # " << p.doc;
    if (!p.unit.empty() && p.unit != "1") os << " [" << p.unit << "]";
    os << "; " << p.range_text() << "\n";
  }
  return os.str();
}

namespace {
std::string markdown_cell(std::string text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += "\\|";
    else out += c;
  }
  return out;
}
}  // namespace

std::string ParamList::dump_markdown() const {
  std::ostringstream os;
  std::string section = "\x01";  // no section yet
  for (const auto& p : params_) {
    const auto dot = p.key.rfind('.');
    const std::string this_section = dot == std::string::npos ? "" : p.key.substr(0, dot);
    if (this_section != section) {
      section = this_section;
      os << "\n### " << (section.empty() ? "top level" : "`" + section + "`") << "\n\n"
         << "| key | default | unit | range | meaning |\n|---|---|---|---|---|\n";
    }
    os << "| `" << p.key << "` | `" << markdown_cell(p.value_text()) << "` | " << (p.unit == "1" ? "" : p.unit) << " | "
       << markdown_cell(p.range_text()) << " | " << markdown_cell(p.doc) << " |\n";
  }
  return os.str();
}

void apply_preset(ParamList& list, const std::vector<Preset>& presets, const std::string& name) {
  if (name.empty() || name == "default") return;
  for (const Preset& preset : presets) {
    if (preset.name != name) continue;
    for (const std::string& assignment : preset.assignments) list.set_assignment(assignment);
    return;
  }
  std::string choices = "default";
  for (const Preset& preset : presets) choices += ", " + preset.name;
  throw ConfigError("--preset " + name + ": unknown preset; expected one of: " + choices);
}

}  // namespace tidewatch
