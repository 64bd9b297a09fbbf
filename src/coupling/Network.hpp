#pragma once
// Monolithic time marching of a network of vessels (DESIGN.md §7). One step tⁿ → tⁿ⁺¹:
//   1. outgoing invariants at every vessel end, from tⁿ;
//   2. 0D states (Windkessels, …) by RK4 with the 1D end values of tⁿ;
//   3. Lax–Wendroff interiors of all vessels;
//   4. every end solved from its invariant and what it is attached to.
// Each phase touches disjoint data per vessel or per end, so it runs in parallel and the result
// does not depend on the number of threads.

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/Model.hpp"
#include "coupling/Couplers.hpp"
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
  };
  StepLimit stableStep(double cfl) const;

  /// One step of length dt (caller guarantees stability).
  void step(double dt);

  /// Blood volume: Σ ∫A dx of the vessels plus the 0D compliances' volumes [m³].
  double volume() const;
  int gridNodes() const;

  /// Throws SimulationError naming vessel, node, time and the last values if any state is not
  /// physical (A ≤ 0, NaN, Inf).
  void checkPhysical() const;

  const std::vector<std::unique_ptr<Coupler>>& couplers() const { return couplers_; }
  /// The bed couplers, in model order (for results).
  const std::vector<const BedCoupler*>& beds() const { return beds_; }
  const std::vector<const JunctionCoupler*>& junctions() const { return junctions_; }
  /// The heart, or nullptr for an open network.
  const HeartCoupler* heart() const { return heart_; }

 private:
  /// Static, balanced partition of the step's work into one chunk per worker (rebuilt when the
  /// worker count changes). Who computes what never changes the result: every item writes only
  /// its own data.
  struct Chunk {
    std::vector<int> vessels, couplers;
  };
  void partition(int workers);
  std::vector<Chunk> chunks_;
  std::vector<std::vector<int>> solveChunks_;
  int partitionedFor_ = 0;

  std::vector<solvers::Vessel> vessels_;
  std::vector<std::unique_ptr<Coupler>> couplers_;
  std::vector<const BedCoupler*> beds_;
  std::vector<const JunctionCoupler*> junctions_;
  const HeartCoupler* heart_ = nullptr;
  double t_ = 0.0;
};

}  // namespace hemoloop::coupling
