#pragma once
// Probe samples as a long-form CSV: one row per probe per output time, SI units,
//   probe,t_s,P_Pa,Q_m3_s,A_m2
// which pandas reads with read_csv and pivots with df.pivot(index="t_s", columns="probe").
// Streamed to a temporary name in the run's folder and renamed into place by close(), so that
// probes.csv is always one run's, whole. Write errors (full disk, removed directory) are
// detected and raised, never silently dropped.

#include <memory>
#include <string>
#include <vector>

#include "coupling/Simulation.hpp"

namespace hemoloop::io {

struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class OutputDir;
class AtomicFile;

class ProbeCsvWriter final : public coupling::ProbeSink {
 public:
  ProbeCsvWriter(const OutputDir& dir, const std::string& name, std::vector<std::string> probeNames);
  ~ProbeCsvWriter() override;  ///< unclosed: the temporary is removed, any previous file stays
  ProbeCsvWriter(const ProbeCsvWriter&) = delete;
  ProbeCsvWriter& operator=(const ProbeCsvWriter&) = delete;
  void sample(double t, const std::vector<coupling::ProbeValue>& values) override;
  /// Moves the file into place; throws OutputError if anything failed to reach the disk.
  void close();

 private:
  std::vector<std::string> names_;
  std::unique_ptr<AtomicFile> f_;
};

}  // namespace hemoloop::io
