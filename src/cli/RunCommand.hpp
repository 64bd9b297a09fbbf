#pragma once
// `hemoloop run`: load a model, run it, write DIR/probes.csv and DIR/summary.json.

#include <optional>
#include <string>

namespace hemoloop::cli {

struct RunOptions {
  std::string model;  ///< model file; empty = the built-in default model
  std::string out = "out";
  int threads = 0;  ///< 0 = all cores
  std::optional<double> dx, cfl, duration, tolerance;
  std::optional<int> cycles;
  bool quiet = false;
};

/// Exit codes: 0 done, 1 bad model, 3 the run failed (non-physical state), 4 output failed.
int runCommand(const RunOptions& opt);

/// The model `hemoloop run` uses when none is given.
std::string defaultModelPath();

}  // namespace hemoloop::cli
