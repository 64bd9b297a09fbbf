#pragma once
// Monolithic time marching of a network of vessels (docs/numerics.md §7). One step tⁿ → tⁿ⁺¹:
//   1. every vessel by VesselStepper (outgoing invariants from tⁿ, interior, its own boundary
//      conditions), and every coupler's 0D state (Couplers.hpp) from the 1D end values of tⁿ;
//   2. every coupled end solved by its coupler from the vessels' outgoing invariants.
// Each phase touches disjoint data per vessel or per element, so it runs in parallel and the
// result does not depend on the number of threads.

#include <algorithm>
#include <array>
#include <atomic>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "coupling/Couplers.hpp"
#include "coupling/CycleRecord.hpp"
#include "model/Model.hpp"
#include "model/Topology.hpp"
#include "solvers/Vessel.hpp"

namespace hemoloop::coupling {

/// A run that became non-physical or could not be advanced; says where and when.
struct SimulationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Network {
 public:
  explicit Network(const model::Model& m);

  std::vector<solvers::Vessel>& vessels() { return vessels_; }
  const std::vector<solvers::Vessel>& vessels() const { return vessels_; }
  double time() const { return t_; }
  void setTime(double t) { t_ = t; }

  /// Largest stable step over all vessels for Courant number `cfl`, and where it is limited.
  struct StepLimit {
    double dt;
    int vessel;
    int node;
    double rate;  ///< the limiting vessel's (|u| + c)/Δx: dt = cfl / rate
  };
  StepLimit stableStep(double cfl) const;

  /// One step of length dt (caller guarantees stability).
  void step(double dt);

  /// Local time stepping (numerics.time_stepping = "local"): one coupling interval t → t + Δt_c in
  /// which every vessel takes its own stable steps h_v = Δt_c / n_v (n_v from its own Courant
  /// limit at t), instead of all vessels taking the network's smallest step:
  ///   A. the couplers' 0D states: `zeroDSubsteps` RK4 steps over Δt_c with the 1D end values of t;
  ///   B. each vessel alone (VesselStepper): its n_v steps, its boundary conditions stepped with
  ///      it; an end coupled to a junction, bed or the heart takes, at the inner sub-steps, the
  ///      incoming invariant of that end's last coupled solve (held);
  ///   C. the couplers solve their ends at t + Δt_c, as in `step`.
  /// All three run in one parallel region: A from the end values captured at t; each coupler's C
  /// as soon as its vessels' B and its own A are done (each item reads and writes what it would
  /// in three separate phases, so the result does not depend on the threads).
  /// What it costs: a coupled end sees its neighbours only every Δt_c (first order in Δt_c, where
  /// `step` couples every step). The 0D sub-steps: the global step count of the initial state,
  /// fixed for the run (RK4 of the beds and heart does not depend on the vessels' Courant limit).
  struct IntervalReport {
    long long nodeUpdates = 0;  ///< Σ n_v · nodes_v
    int finestSubsteps = 0;     ///< max n_v: the finest vessel's steps in this interval
    int zeroDSubsteps = 0;      ///< the 0D elements' RK4 steps
  };
  IntervalReport advanceInterval(double dtc, double cfl);
  bool localStepping() const { return local_; }
  /// Call after writing vessel states from outside (a restored checkpoint): drops what
  /// advanceInterval kept from the last interval.
  void stateReplaced() { checkedByInterval_ = false; }

  /// Local time stepping: the vessel sites of a sample of the state now (recorder::vessel) are
  /// taken by each vessel's own task at the start of the next advanceInterval, before it moves
  /// the vessel, instead of in a pass of their own, into a stage of up to kStagedRows samples
  /// side by side that is appended to r's series block by block. flushRecord appends all
  /// (taking a sample still pending now); the caller flushes before reading r, and drops
  /// (dropRecord) what it will not read.
  void recordVesselsAtNextInterval(CycleRecord& r);
  void flushRecord();
  void dropRecord();

  /// Solute transport: from now on every step or interval records, per vessel, the blood volume
  /// that crossed each interior face (the scheme's own fluxes, VesselStepper's faceVolume), reset
  /// at the start of the next one.
  void recordFaceVolumes() {
    faceVolume_.resize(vessels_.size());
    for (std::size_t v = 0; v < vessels_.size(); ++v) faceVolume_[v].assign(std::size_t(vessels_[v].cells()), 0.0);
  }
  /// Vessel v's face volumes of the last step or interval [m³] (empty unless recordFaceVolumes).
  const std::vector<double>& faceVolumes(int v) const { return faceVolume_.at(std::size_t(v)); }

  /// Blood volume: Σ ∫A dx of the vessels plus the 0D compliances' volumes [m³].
  double volume() const;
  int gridNodes() const;

  /// Throws SimulationError naming vessel, node, time and the last values if any state is not
  /// physical (A ≤ 0, NaN, Inf).
  void checkPhysical() const;

  const model::Topology& topology() const { return topo_; }
  /// Every element: the model's boundary conditions first (model order), then the couplers
  /// (junctions, drain groups, heart). Their states make a checkpoint.
  const std::vector<std::unique_ptr<Element>>& couplers() const { return el_.all; }
  /// The beds, in model order (for results).
  const std::vector<solvers::RlcBed*>& beds() const { return el_.beds; }
  const std::vector<JunctionCoupler*>& junctions() const { return el_.junctions; }
  /// The heart, or nullptr for an open network.
  const HeartCoupler* heart() const { return el_.heart; }

 private:
  /// Static, balanced partition of the step's work into one chunk per worker (rebuilt when the
  /// worker count changes). Who computes what never changes the result: every item writes only
  /// its own data.
  struct Chunk {
    std::vector<int> vessels, couplers;
  };
  void partition(int workers);
  /// Estimated relative costs for the partitions: per grid node of a vessel's interior, and of a
  /// coupler's end solve.
  double interiorCostPerNode(int vessel) const;
  double solveCost(int coupler) const;
  std::vector<Chunk> chunks_;
  std::vector<std::vector<int>> solveChunks_;
  int partitionedFor_ = 0;

  /// The error for vessel `vessel`, at `node` or, if −1, its first non-physical node.
  SimulationError nonPhysical(int vessel, int node = -1) const;

  /// Vessel vi over [t, t + dt] in n sub-steps, coupled ends held at `win` (their incoming
  /// invariants at t), left for the couplers at the last sub-step.
  void advanceVessel(int vi, double dt, int n, const double (&win)[2]);
  /// Coupler c: its 0D state from the vessels' end values, and its ends' solve.
  void advanceCoupler(int c, double t, double dt);
  void captureEnds(int c);                           ///< the end values advanceCoupler reads, into at_[c]
  void advanceCaptured(int c, double t, double dt);  ///< advanceCoupler from at_[c] as captured
  /// One of coupler c's inputs is done: the last one solves it (advanceInterval).
  void coupledInputReady(int c, double tNew, double dtc);
  void solveCoupler(int c, double tNew, double dt);

  // Local time stepping (advanceInterval).
  void partitionLocal(int workers);
  int advanceVesselLocal(int v, double dtc, double cfl);  ///< returns n_v
  std::vector<int> substeps_;                             ///< [vessel] n_v of the last interval
  mutable std::vector<int> badNode_;                      ///< [vessel] first non-physical node or −1 (checkPhysical)
  std::vector<std::array<int, 2>> endCoupler_;            ///< [vessel][inlet, outlet] coupler or −1
  std::unique_ptr<std::atomic<int>[]> pending_;           ///< [coupler] inputs still running this interval
  // recordVesselsAtNextInterval: [row][vessel][recorder::kVesselValues], rows staged for pendingRecord_.
  static constexpr int kStagedRows = 64;
  double* stagedRow(int k);
  std::vector<double> stage_;
  int stagedRows_ = 0;
  bool rowPending_ = false;  ///< the next interval's vessel tasks take row stagedRows_
  CycleRecord* pendingRecord_ = nullptr;
  int zeroDSubsteps_ = 0;
  double initialRate_ = 0;                  ///< the network's largest (|u|+c)/Δx at t = 0
  mutable bool checkedByInterval_ = false;  ///< badNode_ is current (checkPhysical consumes it)
  bool local_ = false;
  double cfl_ = 0.9;
  std::optional<double> forcedStep_;
  mutable std::vector<double> rates_;  ///< scratch of stableStep
  std::vector<int> vesselOrder_;       ///< by estimated cost, largest first
  std::vector<std::vector<int>> zeroDChunks_;
  int localPartitionedFor_ = 0;

  std::vector<solvers::Vessel> vessels_;
  model::Topology topo_;
  Elements el_;
  std::vector<std::array<BoundaryElement*, 2>> conditions_;  ///< [vessel][inlet, outlet] or null
  std::vector<int> dynamic_;                                 ///< couplers with a 0D state
  std::vector<std::vector<EndState>> at_, out_;              ///< [coupler] scratch
  std::vector<std::vector<EndInput>> in_;
  std::vector<std::vector<double>> faceVolume_;  ///< [vessel][face], when recorded
  double t_ = 0.0;
};

}  // namespace hemoloop::coupling
