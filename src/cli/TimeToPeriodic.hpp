#pragma once
// `hemoloop scaling --time-to-periodic` (issue 19, "scaling revisited"): the wall time to the
// periodic state on p cores, the paper's cycle iteration against the monolithic time marcher, both
// to the same closeness (every vessel's mean flow, the aortic-root pressure and, with a heart, the
// LV and RV P–V within `closeness` of the monolithic periodic state, the way the iteration's tests
// measure it).
//
//   reference   the monolithic marcher from the model's start to J < referenceTol: its last cycle
//               is the periodic state; its own cycles give N_mono (the first cycle from which it
//               stays within closeness). From the coarse start (below) the marcher is traced too.
//   iteration   from the coarse start if any, iterated at p = cores until within closeness
//               (N_iter). Its task times at p = 1 go through the ScheduleSimulator (the same
//               scheduler, colours for Gauss–Seidel orderings); what iterate() spends outside its
//               tasks (acceleration, volume correction, J) is taken as serial:
//                 T_iter(p) = T_coarse(p) + N_iter · (makespan_sim(p) + serial_iter).
//   monolithic  one cycle at its periodic state per p ≤ cores, measured; beyond, from separate
//               passes over that state with the marcher's own pieces (the hot loop itself is not
//               instrumented): every vessel alone through a cycle (VesselStepper, the sub-steps of
//               its own Courant limit, its ends held at their incoming invariants; seconds scaled by
//               the real cycle's node updates over the pass's), and every coupler (junctions, bed
//               drain groups, heart) through a cycle of its 0D advances and end solves, the vessels
//               frozen. The simulator replays them as the marcher's three phases with a barrier
//               after each (colours: advances, vessels, solves; LPT, as the marcher hands out its
//               largest items first), b(p) one fork–join round on p workers (a microbenchmark: an
//               empty tbb::parallel_for over p chunks) and phases the marcher's rounds per cycle:
//                 T_cycle(p) = makespan_lpt(phases, p) + r/p + phases · b(p),
//                 r = T_cycle(1) − Σ costs − phases · b(1)  (its loop, checks, recording, and what
//                 the parts cost more in place than alone: as perfectly parallel, which favours the
//                 marcher; "rest_serial" curves keep r on one worker, the bound that favours the
//                 iteration);
//               b(p) above the cores measured: b(cores) · log2 p / log2 cores (a tree barrier's
//               rounds). T_mono(p) = N_mono · T_cycle(p) (+ T_coarse(p) from the coarse start).
//   coarse      the two-level start: the monolithic marcher on the coarse grid to J < 1e-3, its
//               cycles N_coarse; T_coarse(p) = N_coarse · T_coarse_cycle(p) by the same model.
// Points p ≤ cores are measured (`measured`), the others simulated; both are also given
// simulated at every p, so that p = 1 … cores check the model against the measurement.

#include <atomic>
#include <nlohmann/json.hpp>
#include <string>

#include "model/Model.hpp"

namespace hemoloop::cli {

struct TimeToPeriodicOptions {
  int cores = 2;                      ///< measured p = 1 … cores
  int pMax = 64;                      ///< simulated up to this p
  std::string scheduler = "lpt";      ///< the iteration's
  int split = 1;                      ///< R tasks cut into this many parts
  std::string acceleration = "none";  ///< the iteration's (none, aitken, iqn-ils)
  std::string ordering = "jacobi";    ///< the iteration's
  double coarseDx = 0;                ///< > 0: the two-level start at this grid spacing [m]
  double closeness = 0.01;            ///< relative, of the monolithic periodic state
  double referenceTol = 1e-4;         ///< J of the reference monolithic run
  int maxCycles = 80;                 ///< of the reference run
  int maxIterations = 60;             ///< of the iteration's trace
  int timedIterations = 2;            ///< per p measured (the last one is timed)
  bool quiet = false;
};

/// The measurement; throws coupling::SimulationError when a run fails, coupling::Interrupted when
/// `stop` is set (checked between cycles and iterations), std::invalid_argument for a bad option.
/// Returns scaling.json's "time_to_periodic" block; `csv` gets time_to_periodic.csv.
nlohmann::json timeToPeriodic(const model::Model& m, const TimeToPeriodicOptions& opt, const std::atomic<bool>& stop,
                              std::string& csv);

}  // namespace hemoloop::cli
