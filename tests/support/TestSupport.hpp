#pragma once
// Shared helpers of the test suite: reading the benchmark CSVs, running the CLI, scratch dirs.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace hemoloop::test {

/// The reference data of the tests (tests/data/README.md says where each file comes from).
inline std::string dataDir() { return std::string(HEMOLOOP_SOURCE_DIR) + "/tests/data"; }
inline std::string sourceDir() { return HEMOLOOP_SOURCE_DIR; }

/// A CSV file with '#' comment lines, one header line, numeric or text cells.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    throw std::runtime_error("no column " + name);
  }
  std::vector<double> numbers(const std::string& name) const {
    const int c = col(name);
    std::vector<double> v;
    // strtod, not stod: denormal values (1e-320) are valid data, not errors.
    for (const auto& r : rows) v.push_back(std::strtod(r[c].c_str(), nullptr));
    return v;
  }
};

inline Csv readCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  Csv csv;
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::string cell;
    std::istringstream ss(l);
    while (std::getline(ss, cell, ',')) out.push_back(cell);
    return out;
  };
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (csv.header.empty()) csv.header = split(line);
    else csv.rows.push_back(split(line));
  }
  return csv;
}

/// Linear interpolation of (t, y) at tq (t increasing).
inline double interp(const std::vector<double>& t, const std::vector<double>& y, double tq) {
  if (tq <= t.front()) return y.front();
  if (tq >= t.back()) return y.back();
  std::size_t lo = 0, hi = t.size() - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (t[mid] <= tq ? lo : hi) = mid;
  }
  const double th = (tq - t[lo]) / (t[hi] - t[lo]);
  return y[lo] + th * (y[hi] - y[lo]);
}

/// A fresh scratch directory under the build's test-output folder.
inline std::string scratchDir(const std::string& name) {
  const auto d = std::filesystem::path(HEMOLOOP_TEST_OUT) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

struct CommandResult {
  int exitCode;
  std::string output;  ///< stdout and stderr together
};

/// Runs the hemoloop binary with `args` (a shell-quoted string).
inline CommandResult runHemoloop(const std::string& args) {
  const std::string cmd = std::string("'") + HEMOLOOP_BINARY + "' " + args + " 2>&1";
  std::FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (p && std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

inline void writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

/// The whole file, byte for byte ("" if it cannot be read).
inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace hemoloop::test
