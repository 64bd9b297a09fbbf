#pragma once
// Drives a Network through time: the step size (CFL, or a forced step checked against it),
// sampling of probes every output interval, and the physical-state check. Knows nothing of files:
// samples go to a ProbeSink, progress to a callback.

#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/CycleChange.hpp"
#include "coupling/CirculationTransport.hpp"
#include "coupling/CycleRecord.hpp"
#include "coupling/Network.hpp"
#include "model/Model.hpp"

namespace hemoloop::coupling {

struct ProbeValue {
  double P, Q, A;  ///< [Pa, m³/s, m²]
};

class ProbeSink {
 public:
  virtual ~ProbeSink() = default;
  /// One row per probe, in the model's probe order.
  virtual void sample(double t, const std::vector<ProbeValue>& values) = 0;
};

/// A run stopped on request (SIGINT/SIGTERM); the last cycle boundary is intact.
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunReport {
  double endTime = 0;
  long long steps = 0;
  long long nodeUpdates = 0;              ///< Σ over steps of the grid nodes advanced
  double minStep = 0, maxStep = 0;        ///< [s]
  double volumeStart = 0, volumeEnd = 0;  ///< [m³]
  int gridNodes = 0;
  double wallSeconds = 0;
};

class Simulation {
 public:
  /// Checks a forced time step against the stable limit of the initial state; throws
  /// std::invalid_argument naming the limiting vessel if it is above it.
  explicit Simulation(const model::Model& m);

  Network& network() { return net_; }
  const model::Model& model() const { return model_; }

  using Progress = std::function<void(double t, double tEnd)>;
  using OnSample = std::function<void(double t)>;
  /// Runs [t, t + duration]; calls onSample every output interval (also at the start).
  RunReport run(double duration, const OnSample& onSample, const Progress& progress = {},
                const std::atomic<bool>* stop = nullptr);
  /// Same, writing the probes to a sink.
  RunReport run(double duration, ProbeSink* sink, const Progress& progress = {},
                const std::atomic<bool>* stop = nullptr);

  struct CycleInfo {
    int cycle;
    double J;  ///< NaN for the first cycle
    double wallSeconds;
  };
  using CycleProgress = std::function<void(const CycleInfo&)>;
  struct PeriodicReport {
    RunReport run;
    std::vector<double> J;  ///< J_k for k = 2 … cycles (eq. 26)
    std::vector<double> cycleWallSeconds;
    int cycles = 0;
    bool converged = false;
    /// The last cycle's sample times, re-zeroed at its start (last.t).
    std::vector<double> lastTimes;
    /// The last cycle, everything (its probes: last.probeP / probeQ / probeA).
    CycleRecord last;
    /// The model's probes at sample s of the last cycle (a row of probes.csv).
    std::vector<ProbeValue> lastProbesAt(std::size_t s) const;
    /// How the run ended: a failure (non-physical state) or a stop request leaves the report of
    /// the cycles completed before it, `last` the last complete one (empty if there is none).
    enum class End { Completed, Failed, Interrupted } end = End::Completed;
    std::string error;  ///< what failed or where it stopped
    /// Keeps `record` as the last cycle (and its times in lastTimes).
    void keepLastCycle(CycleRecord&& record);
    /// Runs one cycle: SimulationError and Interrupted end the run here (end, error) instead of
    /// escaping; returns whether the cycle completed.
    bool cycle(const std::function<void()>& body);
    /// The periodic loop of both marchers (a monolithic cycle or an iteration of the cycle
    /// iteration): cycles first … maxCycles, each computed by `body` into a record (returning its
    /// wall seconds); after it, J_k against cycle k − 1 (eq. 26, over
    /// CycleRecord::convergenceSignals; NaN for k = 1), `progress`, and `after`, which says
    /// whether the run has converged (given cycle k's record). A failing or stopped cycle ends the
    /// loop (see `cycle`); the last complete cycle is kept (keepLastCycle). `previous`: the
    /// signals of cycle first − 1 (a resumed run's); later cycles are compared with the record of
    /// the cycle before, which is kept anyway (the last complete cycle), not with a copy of it.
    using CycleBody = std::function<double(int k, CycleRecord& into)>;
    using AfterCycle = std::function<bool(int k, double J, const CycleRecord& record)>;
    void runCycles(int first, int maxCycles, analysis::CycleSignals previous,
                   const std::function<void(const CycleInfo&)>& progress, const CycleBody& body,
                   const AfterCycle& after);
  };
  /// Everything a periodic run needs to continue exactly where it stood at a cycle boundary:
  /// the network's state, the cycles done, J so far, the last cycle's convergence signals.
  struct PeriodicState {
    double time = 0;
    int cyclesDone = 0;
    std::vector<double> J, cycleWallSeconds;
    analysis::CycleSignals previous;
    std::vector<std::vector<double>> A, Q, coupler;  ///< per vessel, per vessel, per coupler
    double volumeStart = 0;
    long long steps = 0, nodeUpdates = 0;
    double wallSeconds = 0, minStep = 0, maxStep = 0;
  };
  /// Snapshot of the network (A, Q, 0D states, time) into s.
  void snapshot(PeriodicState& s) const;
  /// Restores the network from a snapshot (same model).
  void restore(const PeriodicState& s);
  /// Warm start (`run --initial-state`): the vessels' A and Q and every 0D state of `s`, a cycle
  /// boundary of another run of a model with the same elements and grid (its parameters may
  /// differ), at t = 0 (phase 0 of this model's cycle). In a closed loop (a heart and beds) one
  /// uniform shift ΔP = (V_model − V_s)/ΣC of every bed compartment's pressure then keeps this
  /// model's own initial blood volume V_model, on which a closed loop's periodic state depends
  /// (no branch flow changes: those follow pressure differences within a bed). Returns ΔP [Pa];
  /// throws std::invalid_argument naming the first element whose size differs.
  double warmStart(const PeriodicState& s);

  /// The state is the callee's: it may move from it (keep it without copying the signals).
  using CycleBoundary = std::function<void(PeriodicState&)>;
  /// Runs whole cycles of `period` until J_k < tol or maxCycles; J over the convergence nodes
  /// of docs/numerics.md §7 (CycleRecord::convergenceSignals). With `resume`, continues that state (the
  /// network must have been restored from it). `atBoundary` sees the state after every cycle
  /// that is followed by another (for checkpoints). `stop`, when set from another thread or a
  /// signal handler, ends the run at the next coupling step (End::Interrupted); a non-physical
  /// state ends it as End::Failed. Either way the report holds the cycles completed before.
  PeriodicReport runPeriodic(double period, int maxCycles, double tol, const CycleProgress& progress = {},
                             const PeriodicState* resume = nullptr, const CycleBoundary& atBoundary = {},
                             const std::atomic<bool>* stop = nullptr);

  /// Appends the current state to a record (sized on first use).
  void record(CycleRecord& into, double tInCycle) const;

  /// Sub-steps per coupling interval Δt_c for the current state.
  int substeps() const;

  std::vector<ProbeValue> probeValues() const;

  /// Solute transport with the flow from now on, every step or coupling interval (the caller
  /// keeps `t` alive; nullptr detaches it).
  void attachTransport(CirculationTransport* t) {
    transport_ = t;
    if (t) net_.recordFaceVolumes();
  }

 private:
  /// record, from inside run: with local time stepping the vessel sites are left to the next
  /// interval's vessel tasks (Network::recordVesselsAtNextInterval), run flushes the last.
  void recordInRun(CycleRecord& into, double tInCycle);
  void recordAllButVessels(CycleRecord& into, double tInCycle) const;

  const model::Model& model_;
  Network net_;
  CirculationTransport* transport_ = nullptr;
};

}  // namespace hemoloop::coupling
