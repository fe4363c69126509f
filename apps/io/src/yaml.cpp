#include "hexapose/io/yaml.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "hexapose/io/errors.hpp"

namespace hexapose::io {

YamlView YamlView::loadFile(const std::string& path) {
  // yaml-cpp opens a directory, fails reading it and leaks its 2 kB stream buffer on the way
  // out (found by tests/fuzz, LeakSanitizer): refuse directories before it sees them.
  std::error_code ignored;
  if (std::filesystem::is_directory(path, ignored))
    throwAt(path, 0, "cannot read: is a directory, expected a YAML file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throwAt(path, 0, "cannot open");
  } catch (const YAML::Exception& e) {
    throwAt(path, e.mark.line + 1, "YAML syntax error: " + e.msg);
  } catch (const std::exception& e) {
    // A directory (or another unreadable file) opens but fails in the stream with
    // std::ios_base::failure, which names no file (found by tests/fuzz).
    throwAt(path, 0, std::string("cannot read: ") + e.what());
  }
  if (!root || root.IsNull()) throwAt(path, 0, "empty YAML document");
  return YamlView(root, std::make_shared<const std::string>(path), "");
}

YamlView YamlView::loadString(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throwAt(name, e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
  if (!root || root.IsNull()) throwAt(name, 0, "empty YAML document");
  return YamlView(root, std::make_shared<const std::string>(name), "");
}

YamlView::YamlView(YAML::Node node, std::shared_ptr<const std::string> file, std::string key_path)
    : node_(std::move(node)), file_(std::move(file)), key_path_(std::move(key_path)) {}

YamlView YamlView::child(const std::string& key_path, YAML::Node node) const {
  return YamlView(std::move(node), file_, key_path);
}

void YamlView::fail(const std::string& message) const {
  const long line = node_.Mark().is_null() ? 0 : node_.Mark().line + 1;
  if (key_path_.empty()) throwAt(*file_, line, message);
  throwAt(*file_, line, "key '" + key_path_ + "': " + message);
}

bool YamlView::has(const std::string& key) const { return node_.IsMap() && node_[key]; }

YamlView YamlView::operator[](const std::string& key) const {
  if (!node_.IsMap()) fail("expected a map with the key '" + key + "'");
  const YAML::Node value = node_[key];
  const std::string path = key_path_.empty() ? key : key_path_ + "." + key;
  if (!value) fail("missing required key '" + path + "'");
  return child(path, value);
}

std::optional<YamlView> YamlView::optional(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return (*this)[key];
}

void YamlView::allowKeys(std::initializer_list<const char*> allowed) const {
  if (!node_.IsMap()) fail("expected a map");
  for (const auto& item : node_) {
    // A list or map as a key (`[a, b]: 1`) has no text: as<std::string> would throw a bare
    // YAML::BadConversion naming no file (found by tests/fuzz).
    if (!item.first.IsScalar()) {
      YamlView(item.first, file_, key_path_).fail("expected a text key, found a list or map as a key");
    }
    const std::string key = item.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      const std::string path = key_path_.empty() ? key : key_path_ + "." + key;
      YamlView(item.first, file_, path).fail("unknown key (allowed here: " + list + ")");
    }
  }
}

size_t YamlView::size() const {
  if (!node_.IsSequence()) fail("expected a list");
  return node_.size();
}

YamlView YamlView::at(size_t index) const {
  if (!node_.IsSequence() || index >= node_.size())
    fail("expected a list with at least " + std::to_string(index + 1) + " entries");
  return child(key_path_ + "[" + std::to_string(index) + "]", node_[index]);
}

double YamlView::asDouble() const {
  if (!node_.IsScalar()) fail("expected a number");
  double value;
  try {
    value = node_.as<double>();
  } catch (const YAML::Exception&) {
    fail("expected a number, found '" + node_.Scalar() + "'");
  }
  if (!std::isfinite(value)) fail("expected a finite number, found '" + node_.Scalar() + "'");
  return value;
}

long YamlView::asInt() const {
  if (!node_.IsScalar()) fail("expected an integer");
  try {
    return node_.as<long>();
  } catch (const YAML::Exception&) {
    fail("expected an integer, found '" + node_.Scalar() + "'");
  }
}

bool YamlView::asBool() const {
  if (!node_.IsScalar()) fail("expected true or false");
  try {
    return node_.as<bool>();
  } catch (const YAML::Exception&) {
    fail("expected true or false, found '" + node_.Scalar() + "'");
  }
}

std::string YamlView::asString() const {
  if (!node_.IsScalar()) fail("expected a text value");
  return node_.Scalar();
}

std::vector<double> YamlView::asDoubles(std::optional<size_t> expected_size) const {
  if (!node_.IsSequence()) fail("expected a list of numbers");
  if (expected_size && node_.size() != *expected_size) {
    fail("expected " + std::to_string(*expected_size) + " numbers, found " + std::to_string(node_.size()));
  }
  std::vector<double> out;
  for (size_t i = 0; i < node_.size(); ++i) out.push_back(at(i).asDouble());
  return out;
}

Eigen::Vector3d YamlView::asVec3() const {
  const auto v = asDoubles(3);
  return {v[0], v[1], v[2]};
}

double YamlView::getDouble(const std::string& key, double fallback) const {
  return has(key) ? (*this)[key].asDouble() : fallback;
}
long YamlView::getInt(const std::string& key, long fallback) const {
  return has(key) ? (*this)[key].asInt() : fallback;
}
bool YamlView::getBool(const std::string& key, bool fallback) const {
  return has(key) ? (*this)[key].asBool() : fallback;
}
std::string YamlView::getString(const std::string& key, const std::string& fallback) const {
  return has(key) ? (*this)[key].asString() : fallback;
}

void writeYamlText(const std::string& path, const std::string& text, const std::string& what) {
  if (path == "-") {
    std::fputs(text.c_str(), stdout);
    return;
  }
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) throwAt(path, 0, "cannot write the " + what);
}

}  // namespace hexapose::io
