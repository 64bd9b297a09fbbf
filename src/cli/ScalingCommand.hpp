#pragma once
// `hemoloop scaling`: parallel scaling of the cycle iteration (docs/numerics.md §8, paper §5).
// For every scheduler it runs a few iterations on p = 1 … cores workers and measures the
// makespan T(p) and the per-worker busy times T_n; then it replays the p = 1 run's measured task
// times through parallel::ScheduleSimulator for p up to pMax. Writes DIR/scaling.csv and
// DIR/scaling.json and prints, per scheduler, the simulator's p = 2 prediction against the
// measured p = 2 makespan. With timeToPeriodic, then the time to the periodic state of the cycle
// iteration and of the monolithic marcher on p cores (cli/TimeToPeriodic.hpp).
//
// With `costs` set (`--costs FILE`, io/CostProfileFile.hpp) nothing is measured: the cost
// profile is replayed through the simulator for the paper's M1, M2, M4, M8, M16 (sjf on R tasks
// cut into k parts) and for lpt and steal (at `split`), p = 1 … max(24, pMax). The same two files
// are written, every point "measured": false, and scaling.json gets "costs_file" and a "replay"
// block (the profile as replayed, its serial time "serial_s"). S and E are against the
// profile's unsplit serial time (parallel/CostProfile.hpp). Prints each curve's p = 24 point.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "coupling/CycleIteration.hpp"

namespace hemoloop::cli {

struct ScalingOptions {
  std::string model;  ///< empty: the built-in model
  std::string out = "scaling";
  int iterations = 2;                   ///< per measurement; the last one is timed (the first plans from estimates)
  int cores = 0;                        ///< measured p = 1 … cores (0: hardware concurrency)
  int pMax = 64;                        ///< simulated up to this p
  int split = 1;                        ///< R tasks cut into this many parts (the paper's Mk)
  std::vector<std::string> schedulers;  ///< empty: all
  bool quiet = false;
  std::string costs;               ///< a cost profile: replay it instead of measuring
  std::optional<double> overhead;  ///< with costs: seconds per task, in place of the file's overhead_s
  bool overwrite = false;          ///< remove another run's files from DIR first
  std::optional<double> dx;        ///< the model's grid spacing overridden [m]
  /// Also the time to the periodic state on p cores, cycle iteration against the monolithic marcher
  /// (cli/TimeToPeriodic.hpp): scaling.json's "time_to_periodic", DIR/time_to_periodic.csv.
  bool timeToPeriodic = false;
  /// With timeToPeriodic: the iteration's two-level start [m]; < 0: 0.007 m where the grid is
  /// finer than that (the README's best configuration at dx 2 mm), else none; 0: none.
  double coarseStart = -1;
  std::string acceleration = "none";  ///< with timeToPeriodic: the iteration's
  std::string ordering = "jacobi";    ///< with timeToPeriodic: the iteration's
  double closeness = 0.01;            ///< with timeToPeriodic: relative, of the monolithic periodic state
};

/// --cores starts that many workers per measurement, --p-max sizes the simulated schedules.
constexpr int kMaxCores = 256, kMaxSimulatedP = 4096;

/// Exit codes: 0 done, 1 bad model, option or cost profile, 3 the run failed, 4 output failed (or
/// DIR in use or holding another run's results), 130 interrupted (what was measured is written).
int scalingCommand(const ScalingOptions& opt);

/// summary.json's "parallel" block of an iteration run: scheduler, p, split, and per iteration
/// makespan, Σ task seconds, S, E, C_Loss, C_Var, seconds per task kind.
nlohmann::json iterationTimingsJson(const coupling::CycleIteration& it);

}  // namespace hemoloop::cli
