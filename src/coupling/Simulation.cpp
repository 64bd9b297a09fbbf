#include "coupling/Simulation.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace hemoloop::coupling {

Simulation::Simulation(const model::Model& m) : model_(m), net_(m) {
  if (m.numerics.timeStep) {
    const double dt = *m.numerics.timeStep;
    const auto lim = net_.stableStep(1.0);  // Lax–Wendroff is stable up to Courant number 1
    if (dt > lim.dt) {
      const auto& v = net_.vessels()[lim.vessel];
      throw std::invalid_argument(fmt::format(
          "{}: numerics.time_step_s = {:.6g} s is above the stable limit {:.6g} s of vessel '{}' ({}): "
          "Courant number {:.3f} > 1 at node {} (dx = {:.4g} m, c = {:.4g} m/s). Use a step <= {:.6g} s "
          "or leave time_step_s out for the automatic step.",
          m.file, dt, lim.dt, v.id(), v.name(), dt / lim.dt, lim.node, v.dx(), v.waveSpeed(lim.node), lim.dt));
    }
  }
}

int Simulation::substeps() const {
  const double dtc = model_.numerics.couplingDt;
  if (model_.numerics.timeStep) return std::max(1, static_cast<int>(std::lround(dtc / *model_.numerics.timeStep)));
  const auto lim = net_.stableStep(model_.numerics.cfl);
  return std::max(1, static_cast<int>(std::ceil(dtc / lim.dt - 1e-12)));
}

std::vector<ProbeValue> Simulation::probeValues() const {
  std::vector<ProbeValue> out;
  out.reserve(model_.probes.size());
  for (const auto& p : model_.probes) {
    const auto s = net_.vessels()[p.vessel].sampleAt(p.x);
    out.push_back({s.P, s.Q, s.A});
  }
  return out;
}

RunReport Simulation::run(double duration, ProbeSink* sink, const Progress& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  RunReport rep;
  rep.gridNodes = net_.gridNodes();
  rep.volumeStart = net_.volume();
  rep.minStep = INFINITY;
  const double dtc = model_.numerics.couplingDt;
  const long long macro = std::llround(duration / dtc);
  const long long every = std::max(1LL, std::llround(model_.run.outputInterval / dtc));
  const double t0 = net_.time();
  if (sink) sink->sample(net_.time(), probeValues());
  auto lastProgress = wall0;
  for (long long k = 1; k <= macro; ++k) {
    const int n = substeps();
    const double dt = dtc / n;
    if (model_.numerics.timeStep) {
      // A forced step must stay stable as the state evolves.
      const auto lim = net_.stableStep(1.0);
      if (dt > lim.dt) {
        const auto& v = net_.vessels()[lim.vessel];
        throw SimulationError(fmt::format("forced time step {:.6g} s became unstable at t = {:.6f} s in vessel '{}' "
                                          "({}), node {}: Courant number {:.3f} > 1",
                                          dt, net_.time(), v.id(), v.name(), lim.node, dt / lim.dt));
      }
    }
    const double tStart = t0 + double(k - 1) * dtc;
    for (int s = 0; s < n; ++s) {
      net_.step(dt);
      net_.setTime(tStart + double(s + 1) * dt);  // no drift from repeated addition
    }
    net_.setTime(t0 + double(k) * dtc);
    rep.steps += n;
    rep.minStep = std::min(rep.minStep, dt);
    rep.maxStep = std::max(rep.maxStep, dt);
    net_.checkPhysical();
    if (sink && k % every == 0) sink->sample(net_.time(), probeValues());
    if (progress) {
      const auto now = std::chrono::steady_clock::now();
      if (now - lastProgress > std::chrono::seconds(1) || k == macro) {
        progress(net_.time() - t0, duration);
        lastProgress = now;
      }
    }
  }
  rep.endTime = net_.time();
  rep.volumeEnd = net_.volume();
  rep.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (rep.steps == 0) rep.minStep = 0;
  return rep;
}

}  // namespace hemoloop::coupling
