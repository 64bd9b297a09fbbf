#pragma once
// A numeric CSV table: '#' comment lines, one header line, then rows. Text columns (such as the
// probe name of probes.csv) are kept as text. Errors name the file and line.

#include <map>
#include <string>
#include <vector>

namespace hemoloop::io {

class CsvTable {
 public:
  static CsvTable read(const std::string& path);

  const std::vector<std::string>& header() const { return header_; }
  bool has(const std::string& column) const;
  std::vector<double> numbers(const std::string& column) const;
  const std::vector<std::string>& text(const std::string& column) const;
  std::size_t rows() const { return rows_; }
  /// Rows whose `column` equals `value`, as a new table.
  CsvTable where(const std::string& column, const std::string& value) const;

 private:
  std::string path_;
  std::vector<std::string> header_;
  std::map<std::string, std::vector<std::string>> cells_;
  std::size_t rows_ = 0;
};

}  // namespace hemoloop::io
