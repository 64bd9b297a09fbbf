#pragma once
// Drives a Network through time: the step size (CFL, or a forced step checked against it),
// sampling of probes every output interval, and the physical-state check. Knows nothing of files:
// samples go to a ProbeSink, progress to a callback.

#include <functional>
#include <string>
#include <vector>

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

struct RunReport {
  double endTime = 0;
  long long steps = 0;
  double minStep = 0, maxStep = 0;  ///< [s]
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
  /// Runs [t, t + duration] and samples the probes every output interval (also at t = start).
  RunReport run(double duration, ProbeSink* sink, const Progress& progress = {});

  /// Sub-steps per coupling interval Δt_c for the current state.
  int substeps() const;

 private:
  std::vector<ProbeValue> probeValues() const;
  const model::Model& model_;
  Network net_;
};

}  // namespace hemoloop::coupling
