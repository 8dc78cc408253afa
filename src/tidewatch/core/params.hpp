#pragma once
// A small reflection layer for configuration structs.
//
// Each pipeline config struct owns its defaults (in-class initialisers) and has a
// `describe(ParamList&)` method that lists every field once, with its key, unit, valid
// range and the paper symbol it stands for. Everything else -- YAML loading, `--set key=value`
// overrides, `config --dump`, validation -- is generic and lives here, so a parameter is
// declared in exactly one place.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace tidewatch {

/// Thrown for any configuration problem; the message names the key, the value and what was expected.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One documented parameter.
struct Param {
  std::string key;   ///< dotted key, e.g. "udcp.patch_size_px"
  std::string unit;  ///< "px", "m", "1", ...
  std::string doc;   ///< one line: what it does, the paper symbol
  std::variant<double*, int*, bool*, std::string*, std::vector<double>*> value;
  double min = 0.0;  ///< inclusive range for numbers (and each element of a list)
  double max = 0.0;
  std::vector<std::string> choices;  ///< allowed values for strings
  std::size_t min_size = 0;          ///< list length bounds
  std::size_t max_size = 0;

  std::string range_text() const;
  std::string value_text() const;  ///< YAML/flow form of the current value
};

class ParamList {
 public:
  void add(std::string key, double* v, double lo, double hi, std::string unit, std::string doc);
  void add(std::string key, int* v, int lo, int hi, std::string unit, std::string doc);
  void add(std::string key, bool* v, std::string doc);
  void add(std::string key, std::string* v, std::vector<std::string> choices, std::string doc);
  void add(std::string key, std::vector<double>* v, double lo, double hi, std::size_t min_size,
           std::size_t max_size, std::string unit, std::string doc);

  /// Prefixes keys of everything a nested struct adds ("udcp." + key).
  struct Scope {
    ParamList& list;
    std::string prefix;
  };

  const std::vector<Param>& params() const { return params_; }
  const Param* find(const std::string& key) const;

  /// Parses `text` for `key` and stores it; throws ConfigError naming the key and the allowed range.
  void set(const std::string& key, const std::string& text, const std::string& source = "--set");
  /// `key=value` form used on the command line.
  void set_assignment(const std::string& assignment);
  /// Reads a YAML mapping (nested mappings become dotted keys). Errors (ConfigError naming the file, the
  /// key and the line): unknown keys, a key given twice (in one mapping, or nested and dotted), a section
  /// given a value ("udcp: 5") or a value given a section, non-scalar keys, nesting deeper than 16, and a
  /// path that is a directory or cannot be read.
  /// `section: !include FILE` reads FILE's mapping as the section `section` (config/track.yaml includes
  /// the files of its parts); FILE is relative to the including file's directory. An include that is
  /// missing, not a regular file, larger than 1 MiB, not valid YAML or already being read (cyclic) is an
  /// error naming the including file, its line and the included path; a key set by an included file and
  /// again by the includer is given twice.
  void load_yaml_file(const std::string& path);
  /// The same from text; `source_name` names it in messages and, when it is a file's path, includes are
  /// relative to that file's directory (else to the working directory).
  void load_yaml_text(const std::string& text, const std::string& source_name);
  /// Checks every value against its range (used after programmatic edits).
  void validate() const;
  /// Nested YAML with a comment per key giving unit, range and doc.
  std::string dump_yaml() const;
  /// The same as markdown: one table per section (key, default, unit, range, meaning).
  std::string dump_markdown() const;

  std::string prefix;  ///< prepended to keys added while non-empty (see ScopedPrefix)

 private:
  std::vector<Param> params_;
};

/// RAII helper: keys added while alive get `name.` prepended.
class ScopedPrefix {
 public:
  ScopedPrefix(ParamList& list, const std::string& name) : list_(list), saved_(list.prefix) {
    list_.prefix = saved_ + name + ".";
  }
  ~ScopedPrefix() { list_.prefix = saved_; }
  ScopedPrefix(const ScopedPrefix&) = delete;
  ScopedPrefix& operator=(const ScopedPrefix&) = delete;

 private:
  ParamList& list_;
  std::string saved_;
};

/// A named set of `key=value` assignments applied before -c and --set. Each config type with presets
/// lists them in a static `presets()`; "paper" is the published method without this project's additions.
struct Preset {
  std::string name;
  std::string doc;                       ///< one line: what the preset is for
  std::vector<std::string> assignments;  ///< "key=value", applied in order
};

/// Applies the preset `name` from `presets` to `list`. "" and "default" apply nothing; any other name
/// not in `presets` throws ConfigError naming it and the choices.
void apply_preset(ParamList& list, const std::vector<Preset>& presets, const std::string& name);

/// Convenience: builds the list for any config type with a `describe(ParamList&)` member.
template <class Config>
ParamList describe(Config& config) {
  ParamList list;
  config.describe(list);
  return list;
}

}  // namespace tidewatch
