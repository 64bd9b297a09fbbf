#include "io/ProbeCsvWriter.hpp"

#include <cerrno>
#include <cstring>
#include <fmt/format.h>
#include <iterator>

namespace hemoloop::io {

ProbeCsvWriter::ProbeCsvWriter(const std::string& path, std::vector<std::string> names)
    : path_(path), names_(std::move(names)) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw OutputError(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
  if (std::fputs("probe,t_s,P_Pa,Q_m3_s,A_m2\n", f_) < 0)
    throw OutputError(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
}

ProbeCsvWriter::~ProbeCsvWriter() {
  if (f_) std::fclose(f_);
}

void ProbeCsvWriter::sample(double t, const std::vector<coupling::ProbeValue>& values) {
  // fmt's shortest round-trip representation: the CSV reproduces the doubles exactly, and is
  // several times faster to write than printf's %.17g.
  fmt::memory_buffer buf;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto& v = values[i];
    fmt::format_to(std::back_inserter(buf), "{},{:.10g},{},{},{}\n", names_[i], t, v.P, v.Q, v.A);
  }
  if (std::fwrite(buf.data(), 1, buf.size(), f_) != buf.size())
    throw OutputError(fmt::format("writing {} failed: {}", path_, std::strerror(errno)));
}

void ProbeCsvWriter::close() {
  if (!f_) return;
  const bool bad = std::fflush(f_) != 0 || std::ferror(f_);
  const int err = errno;
  const bool closeBad = std::fclose(f_) != 0;
  f_ = nullptr;
  if (bad || closeBad) throw OutputError(fmt::format("writing {} failed: {}", path_, std::strerror(err)));
}

}  // namespace hemoloop::io
