#pragma once
/// Strict YAML access for config files: every lookup knows its file and key path, so an
/// error says `file:line: key 'a.b': what was expected`. Unknown keys are an error
/// (a typo must not pass silently): call `allowKeys` on every map you read.
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hexapose/core/enum_table.hpp"

namespace hexapose::io {

class YamlView {
 public:
  /// Parses `path`; throws InputError naming the file (and line) on a syntax error or an
  /// empty document.
  static YamlView loadFile(const std::string& path);
  /// Parses text (for tests and embedded defaults); `name` stands for the file in messages.
  static YamlView loadString(const std::string& text, const std::string& name);

  YamlView(YAML::Node node, std::shared_ptr<const std::string> file, std::string key_path);

  const std::string& file() const { return *file_; }
  const std::string& keyPath() const { return key_path_; }
  const YAML::Node& node() const { return node_; }

  bool isMap() const { return node_.IsMap(); }
  bool isSequence() const { return node_.IsSequence(); }
  bool has(const std::string& key) const;
  /// Required key of a map; throws naming the missing key.
  YamlView operator[](const std::string& key) const;
  std::optional<YamlView> optional(const std::string& key) const;
  /// Throws naming the first key of this map not in `allowed` (and the allowed ones).
  void allowKeys(std::initializer_list<const char*> allowed) const;

  size_t size() const;              ///< sequence length (throws if not a sequence)
  YamlView at(size_t index) const;  ///< sequence element

  double asDouble() const;  ///< finite number
  long asInt() const;
  bool asBool() const;
  std::string asString() const;
  std::vector<double> asDoubles(std::optional<size_t> expected_size = std::nullopt) const;
  Eigen::Vector3d asVec3() const;

  double getDouble(const std::string& key, double fallback) const;
  long getInt(const std::string& key, long fallback) const;
  bool getBool(const std::string& key, bool fallback) const;
  std::string getString(const std::string& key, const std::string& fallback) const;

  /// The enumerator this scalar names, from the enum's one table (enum_table.hpp: its name or
  /// an older alias); anything else throws `file:line: key: expected one of a, b, got 'x'`.
  template <NamedEnum E>
  E asEnum() const {
    const std::string text = asString();
    if (const auto value = parseEnum<E>(text)) return *value;
    fail("expected one of " + enumChoices<E>() + ", got '" + text + "'");
  }
  template <NamedEnum E>
  E getEnum(const std::string& key, E fallback) const {
    return has(key) ? (*this)[key].asEnum<E>() : fallback;
  }

  /// Throws InputError `file:line: key 'path': message`.
  [[noreturn]] void fail(const std::string& message) const;

 private:
  YamlView child(const std::string& key_path, YAML::Node node) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string key_path_;
};

/// Writes YAML text to `path` ("-": standard output); a failed write throws InputError
/// naming the file and `what` (e.g. "machine file").
void writeYamlText(const std::string& path, const std::string& text, const std::string& what);

}  // namespace hexapose::io
