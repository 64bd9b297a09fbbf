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
  return run(duration, [&](double t) {
    if (sink) sink->sample(t, probeValues());
  }, progress);
}

std::size_t Simulation::convergenceNodeCount() const { return model_.probes.size() + 3 * net_.beds().size(); }

void Simulation::sampleConvergenceNodes(analysis::CycleSignals& into) const {
  std::size_t k = 0;
  for (const auto& p : model_.probes) {
    const auto s = net_.vessels()[p.vessel].sampleAt(p.x);
    into.P[k].push_back(s.P), into.Q[k].push_back(s.Q), ++k;
  }
  for (const auto* b : net_.beds()) {
    const auto& st = b->bed().state();
    for (int c = 0; c < 3; ++c) {
      into.P[k].push_back(st.P[c]);
      into.Q[k].push_back(b->bed().flow(st, c));
      ++k;
    }
  }
}

Simulation::PeriodicReport Simulation::runPeriodic(double period, int maxCycles, double tol,
                                                   const CycleProgress& progress) {
  PeriodicReport rep;
  analysis::CycleSignals prev, cur;
  prev.resize(convergenceNodeCount());
  cur.resize(convergenceNodeCount());
  rep.run.volumeStart = net_.volume();
  rep.run.minStep = INFINITY;
  for (int k = 1; k <= maxCycles; ++k) {
    cur.clearSamples();
    const double t0 = net_.time();
    std::vector<double> times;
    std::vector<std::vector<ProbeValue>> probes;
    const RunReport r = run(period, [&](double t) {
      sampleConvergenceNodes(cur);
      times.push_back(t - t0);
      probes.push_back(probeValues());
    });
    rep.run.steps += r.steps;
    rep.run.wallSeconds += r.wallSeconds;
    rep.run.minStep = std::min(rep.run.minStep, r.minStep);
    rep.run.maxStep = std::max(rep.run.maxStep, r.maxStep);
    rep.cycles = k;
    rep.cycleWallSeconds.push_back(r.wallSeconds);
    rep.lastTimes = std::move(times);
    rep.lastProbes = std::move(probes);
    double J = NAN;
    if (k > 1) {
      J = analysis::cycleChange(prev, cur);
      rep.J.push_back(J);
    }
    if (progress) progress({k, J, r.wallSeconds});
    std::swap(prev, cur);
    if (k > 1 && J < tol) {
      rep.converged = true;
      break;
    }
  }
  rep.run.endTime = net_.time();
  rep.run.volumeEnd = net_.volume();
  rep.run.gridNodes = net_.gridNodes();
  return rep;
}

RunReport Simulation::run(double duration, const OnSample& onSample, const Progress& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  RunReport rep;
  rep.gridNodes = net_.gridNodes();
  rep.volumeStart = net_.volume();
  rep.minStep = INFINITY;
  const double dtc = model_.numerics.couplingDt;
  const long long macro = std::llround(duration / dtc);
  const long long every = std::max(1LL, std::llround(model_.run.outputInterval / dtc));
  const double t0 = net_.time();
  if (onSample) onSample(net_.time());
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
    if (onSample && k % every == 0) onSample(net_.time());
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
