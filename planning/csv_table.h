#pragma once
// A numeric CSV table read with line numbers, for the track and raceline loaders (setup code).

#include <string>
#include <vector>

namespace chicane::planning {

struct CsvTable {
  std::string path;
  std::vector<std::string> header;  ///< column names if the file has a header line (or "# a,b" comment first)
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;  ///< 1-based source line of each row
};

/// Reads a CSV of finite numbers. Lines that are empty or start with '#' are skipped, except that a
/// first comment line of names ("# x_m,y_m") becomes the header; a first line whose first field
/// starts with a letter is the header. Every row must have between min_columns and max_columns
/// fields. Throws std::runtime_error "path:line: ..." on a non-numeric, NaN/infinite or missing field.
CsvTable ReadNumericCsv(const std::string& path, int min_columns, int max_columns);

/// Index of a header column, or -1.
int ColumnIndex(const CsvTable& table, const std::string& name);

}  // namespace chicane::planning
