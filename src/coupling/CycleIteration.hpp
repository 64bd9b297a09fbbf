#pragma once
// Cycle iteration (DESIGN.md §7, paper eq. 25): waveform relaxation of the closed loop over whole
// cardiac cycles. Iteration k computes one cycle [0, τ] of every subsystem from the others' time
// series of iteration k−1, sampled every Δt_c:
//
//   F  one task per vessel: the vessel alone over the cycle with its own stable step (sub-steps
//      within Δt_c). Its ends are driven by k−1 data: a junction end by the incoming Riemann
//      invariant W_in(t) that R produced (imposed with the vessel's own outgoing invariant, as a
//      non-reflecting end with W_in(t)); a bed artery outlet by P_al(t) behind R_in; a bed-fed
//      vein inlet by Σ Q_vn(t); the aortic root by Q_av(t); a caval outlet by P_ra(t). Ends closed
//      by a boundary condition of their own (flow, pressure, Windkessel) are part of the task.
//      Records W_out(t) and the end states every Δt_c.
//   C  one task per bed: RlcBed over the cycle from its artery's outlet Q(t) and its vein's inlet
//      P(t) of k−1; records P_al(t) and Q_vn(t).
//   H  the heart over the cycle from the aortic-root P(t) and the caval Q(t) of k−1; records
//      Q_av(t) and P_ra(t).
//   R  one task per junction: JunctionSolver at every sample from the adjacent ends' W_out(t) of
//      k−1 (Newton started from those ends' areas of k−1, never from a neighbouring sample, so a
//      sample's result does not depend on how the interval is split); records every end's
//      incoming invariant W_in = u − sΓ(A).
//
// Every task reads only iteration k−1's series and writes only its own outputs (double
// buffered), so results are bit-identical for every scheduler, split and thread count. The state
// at the end of iteration k (grids, Windkessels, beds, heart) starts iteration k+1. The k = 0
// series is the model's initial state held constant.
//
// J_k (eq. 26) over CycleRecord::convergenceSignals, as in the monolithic scheme, so both report
// the same Simulation::PeriodicReport.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "coupling/CycleRecord.hpp"
#include "coupling/Simulation.hpp"
#include "model/Model.hpp"
#include "parallel/Executor.hpp"
#include "parallel/Task.hpp"
#include "solvers/BoundaryConditions.hpp"
#include "solvers/Heart.hpp"
#include "solvers/RlcBed.hpp"
#include "solvers/Vessel.hpp"

namespace hemoloop::coupling {

struct IterationOptions {
  std::string scheduler = "sjf";  ///< sjf, lpt, steal
  int threads = 1;                ///< p
  int split = 1;                  ///< each R task cut into this many sub-interval parts
  /// Under-relaxation of what the subsystems exchange (junction invariants, bed and heart series):
  /// next input = ω·new + (1 − ω)·previous. 1 is eq. 25 as written; the fixed point is the same.
  double relaxation = 1.0;
};

/// Timing of one iteration's task set.
struct IterationTiming {
  int iteration = 0;
  double makespan = 0;       ///< T(p) [s]
  double taskSeconds = 0;    ///< Σ task times ≈ T(1) [s]
  double speedup = 1, efficiency = 1;  ///< taskSeconds / makespan, / p
  double cLoss = 0, cVar = 0;          ///< percent, from the per-worker busy times
  std::array<double, 4> kindSeconds{};  ///< Σ task times per kind F, C, H, R
  parallel::ExecutionReport report;
};

class CycleIteration {
 public:
  /// Needs the model's period (run.period_s). Throws std::invalid_argument on a bad option.
  CycleIteration(const model::Model& m, IterationOptions opt = {});
  ~CycleIteration();

  /// Iterations of one period until J_k < tol or maxIterations; the same report as the
  /// monolithic Simulation::runPeriodic (J_k for k = 2 …, the last iteration's record).
  Simulation::PeriodicReport runPeriodic(int maxIterations, double tol, const Simulation::CycleProgress& progress = {});

  /// One iteration; fills `record` (may be null) with the cycle it computed.
  IterationTiming iterate(CycleRecord* record);

  /// The task set of an iteration (after splitting), with the expected times the schedulers see.
  const std::vector<parallel::Task>& tasks() const { return tasks_; }
  const std::vector<IterationTiming>& timings() const { return timings_; }
  const std::vector<solvers::Vessel>& vessels() const { return vessels_; }
  /// Blood volume: vessels, Windkessels, beds, heart [m³].
  double volume() const;
  int iterations() const { return iteration_; }
  double period() const { return period_; }
  const IterationOptions& options() const { return opt_; }

 private:
  enum class EndKind { Boundary, Junction, BedArtery, BedDrain, HeartAorta, HeartCava };
  struct EndRole {
    EndKind kind = EndKind::Boundary;
    int index = -1;  ///< boundary condition, junction, bed (artery) or drain index
    int slot = -1;   ///< junction: the end's position in the junction
  };
  /// One iteration's exchanged series, [..][sample n = 0 … N].
  struct Series {
    std::vector<std::array<std::vector<double>, 2>> Wout, A, Q, P;  ///< [vessel][inlet, outlet]
    std::vector<std::vector<std::vector<double>>> Win;               ///< [junction][end]
    std::vector<std::vector<double>> Pal, Qvn;                       ///< [bed]
    std::vector<double> Qav, Pra;
  };

  void initialSeries();
  void runVessel(int v, const Series& in, Series& out, CycleRecord* rec);
  void runBed(int b, const Series& in, Series& out, CycleRecord* rec);
  void runHeart(const Series& in, Series& out, CycleRecord* rec);
  void runJunction(int j, int n0, int n1, const Series& in, Series& out);
  void buildTasks();
  bool recordsAt(long long n) const { return n % every_ == 0; }

  const model::Model& model_;
  IterationOptions opt_;
  double period_ = 0, dtc_ = 0;
  long long N_ = 0, every_ = 1;
  int zeroDSubsteps_ = 1;
  double t0_ = 0;  ///< absolute start time of the next iteration
  int iteration_ = 0;

  std::vector<solvers::Vessel> vessels_;
  std::vector<std::array<EndRole, 2>> roles_;
  std::vector<std::unique_ptr<solvers::EndCondition>> conds_;  ///< model boundaries, by index
  std::vector<int> condVessel_;
  std::vector<solvers::RlcBed> beds_;
  std::vector<std::vector<int>> drains_;  ///< [drain] beds feeding one vein inlet
  std::vector<double> drainResistance_;   ///< [drain] their venule resistances in parallel
  std::unique_ptr<solvers::Heart> heart_;
  std::vector<std::vector<int>> vesselProbes_;
  std::vector<double> vesselMinStep_, vesselMaxStep_;  ///< [vessel], of the last iteration
  std::vector<long long> vesselSteps_;
  std::vector<std::array<double, 2>> lastWout_;  ///< W_out at the end of the previous iteration

  Series prev_, cur_;
  CycleRecord* rec_ = nullptr;  ///< the record the current iteration's tasks fill
  std::vector<parallel::Task> tasks_;
  std::vector<IterationTiming> timings_;
};

}  // namespace hemoloop::coupling
