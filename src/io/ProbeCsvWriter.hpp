#pragma once
// Probe samples as a long-form CSV: one row per probe per output time, SI units,
//   probe,t_s,P_Pa,Q_m3_s,A_m2
// which pandas reads with read_csv and pivots with df.pivot(index="t_s", columns="probe").
// Write errors (full disk, removed directory) are detected and raised, never silently dropped.

#include <cstdio>
#include <string>
#include <vector>

#include "coupling/Simulation.hpp"

namespace hemoloop::io {

struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class ProbeCsvWriter final : public coupling::ProbeSink {
 public:
  ProbeCsvWriter(const std::string& path, std::vector<std::string> probeNames);
  ~ProbeCsvWriter() override;
  ProbeCsvWriter(const ProbeCsvWriter&) = delete;
  ProbeCsvWriter& operator=(const ProbeCsvWriter&) = delete;
  void sample(double t, const std::vector<coupling::ProbeValue>& values) override;
  /// Flushes and closes; throws OutputError if anything failed to reach the disk.
  void close();

 private:
  std::string path_;
  std::vector<std::string> names_;
  std::FILE* f_ = nullptr;
};

}  // namespace hemoloop::io
