#include "common/yaml_validation.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace chicane::common {

namespace {

std::string RangeText(double lo, double hi) {
  std::ostringstream s;
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}

}  // namespace

YAML::Node LoadYamlText(const std::string& text, const std::string& origin) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::ostringstream s;
    s << origin;
    if (e.mark.line >= 0) s << ":" << e.mark.line + 1;
    s << ": YAML syntax error: " << e.msg;
    throw std::runtime_error(s.str());
  }
}

std::string ReadTextFile(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open " + what);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

YAML::Node LoadYamlFile(const std::string& path, const std::string& what) {
  return LoadYamlText(ReadTextFile(path, what), path);
}

std::string Where(const std::string& origin, const YAML::Node& node) {
  if (node && node.Mark().line >= 0) return origin + ":" + std::to_string(node.Mark().line + 1);
  return origin;
}

void FailAt(const std::string& origin, const YAML::Node& node, const std::string& message) {
  throw std::runtime_error(Where(origin, node) + ": " + message);
}

void FailKey(const std::string& origin, const YAML::Node& node, const std::string& key, const std::string& why) {
  FailAt(origin, node, "key '" + key + "': " + why);
}

double ReadNumber(const std::string& origin, const YAML::Node& node, const std::string& key, double lo, double hi) {
  if (!node.IsScalar()) FailKey(origin, node, key, "must be a number");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    FailKey(origin, node, key, "'" + node.Scalar() + "' is not a number");
  }
  if (!std::isfinite(v) || v < lo || v > hi)
    FailKey(origin, node, key, "value " + node.Scalar() + " outside " + RangeText(lo, hi));
  return v;
}

int ReadInteger(const std::string& origin, const YAML::Node& node, const std::string& key, int lo, int hi) {
  int v = 0;
  try {
    if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "not a scalar");
    v = node.as<int>();
  } catch (const YAML::Exception&) {
    FailKey(origin, node, key, "must be an integer");
  }
  if (v < lo || v > hi) FailKey(origin, node, key, "value " + std::to_string(v) + " outside " + RangeText(lo, hi));
  return v;
}

bool ReadBool(const std::string& origin, const YAML::Node& node, const std::string& key) {
  try {
    if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "not a scalar");
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    FailKey(origin, node, key, "must be true or false");
  }
}

std::string ReadString(const std::string& origin, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) FailKey(origin, node, key, "must be a string");
  return node.Scalar();
}

std::vector<double> ReadNumberList(const std::string& origin, const YAML::Node& node, const std::string& key,
                                   double lo, double hi) {
  if (!node.IsSequence()) FailKey(origin, node, key, "must be a list of numbers");
  std::vector<double> out;
  out.reserve(node.size());
  for (std::size_t i = 0; i < node.size(); ++i)
    out.push_back(ReadNumber(origin, node[i], key + "[" + std::to_string(i) + "]", lo, hi));
  return out;
}

int ReadChoice(const std::string& origin, const YAML::Node& node, const std::string& key,
               const std::vector<std::string>& choices) {
  const std::string text = ReadString(origin, node, key);
  for (std::size_t i = 0; i < choices.size(); ++i)
    if (choices[i] == text) return static_cast<int>(i);
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  FailKey(origin, node, key, "'" + text + "' is not one of: " + list);
}

// ---- YamlSection ----

YamlSection::YamlSection(std::string origin, YAML::Node node, std::string prefix)
    : origin_(std::move(origin)), node_(std::move(node)), prefix_(std::move(prefix)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    if (prefix_.empty()) FailAt(origin_, node_, "expected a mapping at the top level");
    FailKey(origin_, node_, prefix_, "must be a mapping");
  }
}

YamlSection::YamlSection(std::string origin, YAML::Node node, std::string prefix, const std::set<std::string>& keys,
                         Keys rule)
    : YamlSection(std::move(origin), std::move(node), std::move(prefix)) {
  const YAML::Node& n = node_;
  if (rule == Keys::kRequired && !n.IsMap()) {
    if (prefix_.empty()) FailAt(origin_, n, "expected a mapping at the top level");
    FailKey(origin_, n, prefix_, "must be a mapping");
  }
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (keys.count(k) == 0) FailKey(origin_, kv.first, Full(k), "unknown key");
    }
  }
  if (rule == Keys::kRequired)
    for (const std::string& k : keys)
      if (!n[k]) FailKey(origin_, n, Full(k), "missing");
  read_ = keys;
}

std::string YamlSection::Full(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }

void YamlSection::Fail(const std::string& key, const std::string& why) const {
  const YAML::Node& n = node_;
  FailKey(origin_, Has(key) ? n[key] : n, Full(key), why);
}

bool YamlSection::Has(const std::string& key) const {
  const YAML::Node& n = node_;
  return n && n.IsMap() && n[key];
}

YAML::Node YamlSection::Required(const std::string& key) {
  read_.insert(key);
  if (!Has(key)) Fail(key, "missing");
  const YAML::Node& n = node_;
  return n[key];
}

void YamlSection::Number(const std::string& key, double lo, double hi, double* value) {
  if (Has(key)) *value = Number(key, lo, hi);
  read_.insert(key);
}

void YamlSection::Integer(const std::string& key, int lo, int hi, int* value) {
  if (Has(key)) *value = Integer(key, lo, hi);
  read_.insert(key);
}

void YamlSection::Bool(const std::string& key, bool* value) {
  if (Has(key)) *value = ReadBool(origin_, Required(key), Full(key));
  read_.insert(key);
}

void YamlSection::String(const std::string& key, std::string* value) {
  if (Has(key)) *value = String(key);
  read_.insert(key);
}

void YamlSection::Choice(const std::string& key, const std::vector<std::string>& choices, int* index) {
  if (Has(key)) *index = Choice(key, choices);
  read_.insert(key);
}

void YamlSection::NumberList(const std::string& key, double lo, double hi, std::vector<double>* value) {
  if (Has(key)) *value = NumberList(key, lo, hi);
  read_.insert(key);
}

double YamlSection::Number(const std::string& key, double lo, double hi) {
  return ReadNumber(origin_, Required(key), Full(key), lo, hi);
}

int YamlSection::Integer(const std::string& key, int lo, int hi) {
  return ReadInteger(origin_, Required(key), Full(key), lo, hi);
}

std::string YamlSection::String(const std::string& key) { return ReadString(origin_, Required(key), Full(key)); }

int YamlSection::Choice(const std::string& key, const std::vector<std::string>& choices) {
  return ReadChoice(origin_, Required(key), Full(key), choices);
}

std::vector<double> YamlSection::NumberList(const std::string& key, double lo, double hi) {
  return ReadNumberList(origin_, Required(key), Full(key), lo, hi);
}

YamlSection YamlSection::Child(const std::string& key) {
  read_.insert(key);
  return YamlSection(origin_, Has(key) ? Required(key) : YAML::Node(), Full(key));
}

YamlSection YamlSection::Child(const std::string& key, const std::set<std::string>& keys, Keys rule) {
  read_.insert(key);
  if (rule == Keys::kRequired) return YamlSection(origin_, Required(key), Full(key), keys, rule);
  return YamlSection(origin_, Has(key) ? Required(key) : YAML::Node(), Full(key), keys, rule);
}

void YamlSection::RejectUnknownKeys() const {
  const YAML::Node& n = node_;
  if (!n || !n.IsMap()) return;
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (read_.count(k) == 0) FailKey(origin_, kv.first, Full(k), "unknown key");
  }
}

}  // namespace chicane::common
