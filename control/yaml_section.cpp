#include "control/yaml_section.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace chicane::control {

YamlSection::YamlSection(std::string origin, YAML::Node node, std::string prefix)
    : origin_(std::move(origin)), node_(std::move(node)), prefix_(std::move(prefix)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) FailAt(node_, prefix_.empty() ? "(top)" : prefix_, "must be a mapping");
}

std::string YamlSection::Full(const char* key) const { return prefix_.empty() ? key : prefix_ + "." + key; }

void YamlSection::FailAt(const YAML::Node& at, const std::string& full_key, const std::string& why) const {
  std::ostringstream s;
  s << origin_;
  if (at && at.Mark().line >= 0) s << ":" << at.Mark().line + 1;
  s << ": key '" << full_key << "': " << why;
  throw std::runtime_error(s.str());
}

void YamlSection::Fail(const char* key, const std::string& why) const {
  const YAML::Node n = (node_ && node_.IsMap() && node_[key]) ? node_[key] : node_;
  FailAt(n, Full(key), why);
}

bool YamlSection::Has(const char* key) const { return node_ && node_.IsMap() && node_[key]; }

void YamlSection::Number(const char* key, double lo, double hi, double* value) {
  read_.insert(key);
  if (!Has(key)) return;
  const YAML::Node n = node_[key];
  if (!n.IsScalar()) FailAt(n, Full(key), "must be a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    FailAt(n, Full(key), "'" + n.Scalar() + "' is not a number");
  }
  if (!std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream r;
    r << "value " << n.Scalar() << " outside [" << lo << ", " << hi << "]";
    FailAt(n, Full(key), r.str());
  }
  *value = v;
}

void YamlSection::Integer(const char* key, int lo, int hi, int* value) {
  read_.insert(key);
  if (!Has(key)) return;
  const YAML::Node n = node_[key];
  int v = 0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
    v = n.as<int>();
  } catch (const YAML::Exception&) {
    FailAt(n, Full(key), "must be an integer");
  }
  if (v < lo || v > hi) {
    std::ostringstream r;
    r << "value " << v << " outside [" << lo << ", " << hi << "]";
    FailAt(n, Full(key), r.str());
  }
  *value = v;
}

void YamlSection::Bool(const char* key, bool* value) {
  read_.insert(key);
  if (!Has(key)) return;
  const YAML::Node n = node_[key];
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
    *value = n.as<bool>();
  } catch (const YAML::Exception&) {
    FailAt(n, Full(key), "must be true or false");
  }
}

void YamlSection::String(const char* key, std::string* value) {
  read_.insert(key);
  if (!Has(key)) return;
  const YAML::Node n = node_[key];
  if (!n.IsScalar()) FailAt(n, Full(key), "must be a string");
  *value = n.Scalar();
}

void YamlSection::Choice(const char* key, const std::vector<std::string>& choices, int* index) {
  std::string text;
  const bool present = Has(key);
  String(key, &text);
  if (!present) return;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (choices[i] == text) {
      *index = static_cast<int>(i);
      return;
    }
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  FailAt(node_[key], Full(key), "'" + text + "' is not one of: " + list);
}

void YamlSection::NumberList(const char* key, double lo, double hi, std::vector<double>* value) {
  read_.insert(key);
  if (!Has(key)) return;
  const YAML::Node n = node_[key];
  if (!n.IsSequence()) FailAt(n, Full(key), "must be a list of numbers");
  std::vector<double> out;
  for (const auto& e : n) {
    double v = 0.0;
    try {
      v = e.as<double>();
    } catch (const YAML::Exception&) {
      FailAt(e, Full(key), "entry is not a number");
    }
    if (!std::isfinite(v) || v < lo || v > hi) {
      std::ostringstream r;
      r << "entry " << e.Scalar() << " outside [" << lo << ", " << hi << "]";
      FailAt(e, Full(key), r.str());
    }
    out.push_back(v);
  }
  *value = out;
}

YamlSection YamlSection::Child(const char* key) {
  read_.insert(key);
  return YamlSection(origin_, Has(key) ? node_[key] : YAML::Node(), Full(key));
}

void YamlSection::RejectUnknownKeys() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (read_.count(k) == 0) FailAt(kv.first, Full(k.c_str()), "unknown key");
  }
}

YAML::Node LoadYamlText(const std::string& text, const std::string& origin) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::ostringstream s;
    s << origin << ":" << e.mark.line + 1 << ": YAML syntax error: " << e.msg;
    throw std::runtime_error(s.str());
  }
}

YAML::Node LoadYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return LoadYamlText(buffer.str(), path);
}

}  // namespace chicane::control
