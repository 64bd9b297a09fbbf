#include "io/ProbeCsvWriter.hpp"

#include <fmt/format.h>
#include <iterator>

#include "io/OutputDir.hpp"

namespace hemoloop::io {

ProbeCsvWriter::ProbeCsvWriter(const OutputDir& dir, const std::string& name, std::vector<std::string> names)
    : names_(std::move(names)), f_(std::make_unique<AtomicFile>(dir, name)) {
  f_->write("probe,t_s,P_Pa,Q_m3_s,A_m2\n");
}

ProbeCsvWriter::~ProbeCsvWriter() = default;

void ProbeCsvWriter::sample(double t, const std::vector<coupling::ProbeValue>& values) {
  // fmt's shortest round-trip representation: the CSV reproduces the doubles exactly, and is
  // several times faster to write than printf's %.17g.
  fmt::memory_buffer buf;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto& v = values[i];
    fmt::format_to(std::back_inserter(buf), "{},{:.10g},{},{},{}\n", names_[i], t, v.P, v.Q, v.A);
  }
  f_->write(buf.data(), buf.size());
}

void ProbeCsvWriter::close() {
  if (!f_) return;
  auto f = std::move(f_);
  f->commit();
}

}  // namespace hemoloop::io
