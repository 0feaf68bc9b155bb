#include "planning/csv_table.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace chicane::planning {
namespace {

std::string Trim(const std::string& s) {
  std::size_t a = 0;
  std::size_t b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(Trim(field));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

CsvTable ReadNumericCsv(const std::string& path, int min_columns, int max_columns) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  CsvTable t;
  t.path = path;
  std::string raw;
  int line_no = 0;
  bool first_content = true;
  while (std::getline(in, raw)) {
    ++line_no;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    const std::string line = Trim(raw);
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (first_content && t.rows.empty() && t.header.empty()) {
        const std::string rest = Trim(line.substr(1));
        if (!rest.empty() && std::isalpha(static_cast<unsigned char>(rest[0])) && rest.find(',') != std::string::npos) {
          t.header = Split(rest);
        }
      }
      continue;
    }
    const std::vector<std::string> fields = Split(line);
    if (first_content && !fields.empty() && !fields[0].empty() &&
        (std::isalpha(static_cast<unsigned char>(fields[0][0])) || fields[0][0] == '_') &&
        fields[0] != "nan" && fields[0] != "NaN" && fields[0] != "inf") {
      t.header = fields;
      first_content = false;
      continue;
    }
    first_content = false;
    const int n = static_cast<int>(fields.size());
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (n < min_columns) {
      throw std::runtime_error(where + "expected at least " + std::to_string(min_columns) + " columns, found " +
                               std::to_string(n));
    }
    if (n > max_columns) {
      throw std::runtime_error(where + "expected at most " + std::to_string(max_columns) + " columns, found " +
                               std::to_string(n));
    }
    std::vector<double> row(fields.size());
    for (int c = 0; c < n; ++c) {
      const std::string& f = fields[static_cast<std::size_t>(c)];
      double v = 0.0;
      const char* begin = f.data();
      const char* end = f.data() + f.size();
      if (!f.empty() && *begin == '+') ++begin;
      const auto res = std::from_chars(begin, end, v);
      if (f.empty() || res.ec != std::errc() || res.ptr != end) {
        throw std::runtime_error(where + "column " + std::to_string(c + 1) + ": not a number: '" + f + "'");
      }
      if (!std::isfinite(v)) {
        throw std::runtime_error(where + "column " + std::to_string(c + 1) + ": not finite: '" + f + "'");
      }
      row[static_cast<std::size_t>(c)] = v;
    }
    t.rows.push_back(std::move(row));
    t.lines.push_back(line_no);
  }
  return t;
}

int ColumnIndex(const CsvTable& table, const std::string& name) {
  for (std::size_t i = 0; i < table.header.size(); ++i) {
    if (table.header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace chicane::planning
