#pragma once
// Setup-time helper for the control/ loaders (controllers, supervisor): reads one YAML mapping with
// range checks, remembers which keys were read and rejects the rest. Every error is a
// std::runtime_error "FILE:LINE: key 'a.b.c': reason". Keys are optional: a missing key leaves the
// options struct's documented default in place.

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

namespace chicane::control {

class YamlSection {
 public:
  /// `origin` names the file in messages; `prefix` is the dotted path of this mapping ("" at top).
  YamlSection(std::string origin, YAML::Node node, std::string prefix);

  bool Has(const char* key) const;
  void Number(const char* key, double lo, double hi, double* value);
  void Integer(const char* key, int lo, int hi, int* value);
  void Bool(const char* key, bool* value);
  void String(const char* key, std::string* value);
  /// One of `choices`; writes its index.
  void Choice(const char* key, const std::vector<std::string>& choices, int* index);
  void NumberList(const char* key, double lo, double hi, std::vector<double>* value);
  /// A nested mapping (empty and valid if the key is absent).
  YamlSection Child(const char* key);
  /// Throws for the first key that was never read.
  void RejectUnknownKeys() const;

  [[noreturn]] void Fail(const char* key, const std::string& why) const;
  const std::string& origin() const { return origin_; }

 private:
  std::string Full(const char* key) const;
  [[noreturn]] void FailAt(const YAML::Node& at, const std::string& full_key, const std::string& why) const;

  std::string origin_;
  YAML::Node node_;
  std::string prefix_;
  std::set<std::string> read_;
};

/// Parses a YAML file (or text), throwing "FILE:LINE: ..." on syntax errors.
YAML::Node LoadYamlFile(const std::string& path);
YAML::Node LoadYamlText(const std::string& text, const std::string& origin);

}  // namespace chicane::control
