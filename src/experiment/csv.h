#pragma once
/// @file
/// Minimal CSV (RFC 4180 quoting) for the result tables, and the number format they use.

#include <filesystem>
#include <string>
#include <vector>

namespace vantage::experiment {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  /// Index of a column, or -1.
  int column(const std::string& name) const;
};

/// Reads a CSV file; throws vantage::Error naming the file when it cannot be read or a row has
/// a different number of fields than the header.
CsvTable readCsv(const std::filesystem::path& path);

/// Parses CSV text (`source` names it in errors).
CsvTable parseCsv(const std::string& text, const std::string& source);

/// One CSV line (with '\n'), fields quoted when they hold a comma, quote or line break.
std::string csvLine(const std::vector<std::string>& fields);

/// The shortest text that reads back as the same double; "" for NaN (a missing value).
std::string formatNumber(double v);

/// Parses a cell written by formatNumber; NaN for "".
double parseNumber(const std::string& cell);

}  // namespace vantage::experiment
