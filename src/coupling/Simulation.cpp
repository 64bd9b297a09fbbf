#include "coupling/Simulation.hpp"

#include "coupling/CycleRecorder.hpp"
#include "coupling/VesselStepper.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>
#include <tbb/parallel_for.h>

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
  const auto& num = model_.numerics;
  if (num.timeStep) return substepCount(num.couplingDt, 0.0, num.cfl, num.timeStep);
  return substepCount(num.couplingDt, net_.stableStep(num.cfl).rate, num.cfl, std::nullopt);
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

RunReport Simulation::run(double duration, ProbeSink* sink, const Progress& progress, const std::atomic<bool>* stop) {
  return run(
      duration,
      [&](double t) {
        if (sink) sink->sample(t, probeValues());
      },
      progress, stop);
}

void Simulation::record(CycleRecord& r, double tInCycle) const {
  recordAllButVessels(r, tInCycle);
  // Per vessel in parallel (each writes only its own series): this runs every sample, between
  // the steps' parallel phases, and would otherwise be serial.
  const auto& vs = net_.vessels();
  tbb::parallel_for(std::size_t(0), vs.size(), [&](std::size_t v) { recorder::vessel(r, v, vs[v]); });
}

void Simulation::recordInRun(CycleRecord& r, double tInCycle) {
  if (!net_.localStepping()) return record(r, tInCycle);
  recordAllButVessels(r, tInCycle);
  net_.recordVesselsAtNextInterval(r);  // each vessel's task of the next interval; run flushes the last
}

void Simulation::recordAllButVessels(CycleRecord& r, double tInCycle) const {
  const auto& vs = net_.vessels();
  recorder::size(r, vs.size(), net_.beds().size(), model_.probes.size(),
                 net_.heart() ? &net_.heart()->heart() : nullptr);
  r.t.push_back(tInCycle);
  for (std::size_t b = 0; b < net_.beds().size(); ++b) recorder::bed(r, b, *net_.beds()[b]);
  if (r.hasHeart) recorder::heart(r, net_.heart()->heart());
  if (r.probeSite.size() != model_.probes.size()) {
    r.probeSite.clear();
    for (const auto& p : model_.probes) r.probeSite.push_back(recorder::probeSite(vs[std::size_t(p.vessel)], p.x));
    for (std::size_t p = 0; p < model_.probes.size(); ++p)
      if (r.probeSite[p] >= 0) r.probeSite[p] += 3 * model_.probes[p].vessel;
  }
  for (std::size_t p = 0; p < model_.probes.size(); ++p)
    if (r.probeSite[p] < 0) recorder::probe(r, p, vs[std::size_t(model_.probes[p].vessel)], model_.probes[p].x);
}

void Simulation::PeriodicReport::keepLastCycle(CycleRecord&& record) {
  last = std::move(record);
  lastTimes = last.t;
}

std::vector<ProbeValue> Simulation::PeriodicReport::lastProbesAt(std::size_t s) const {
  std::vector<ProbeValue> row;
  using Q = CycleRecord::Quantity;
  row.reserve(last.probeP.size());
  for (std::size_t p = 0; p < last.probeP.size(); ++p)
    row.push_back({last.probeSeries(p, Q::P)[s], last.probeSeries(p, Q::Q)[s], last.probeSeries(p, Q::A)[s]});
  return row;
}

bool Simulation::PeriodicReport::cycle(const std::function<void()>& body) {
  try {
    body();
    return true;
  } catch (const SimulationError& e) {
    end = End::Failed, error = e.what();
  } catch (const Interrupted& e) {
    end = End::Interrupted, error = e.what();
  }
  return false;
}

void Simulation::PeriodicReport::runCycles(int first, int maxCycles, analysis::CycleSignals prev,
                                           const std::function<void(const CycleInfo&)>& progress, const CycleBody& body,
                                           const AfterCycle& after) {
  // The cycle under way, the last complete one: J_k compares the two records in place (cycle
  // first − 1 is `prev`, a resumed run's signals, freed after its one use).
  CycleRecord cur, done;
  bool doneIsPrevious = false;
  for (int k = first; k <= maxCycles; ++k) {
    double wall = 0;
    if (!cycle([&] { wall = body(k, cur); })) break;
    cycles = k;
    cycleWallSeconds.push_back(wall);
    double J = NAN;
    if (k > 1) {
      J = doneIsPrevious ? analysis::cycleChange(done.convergenceView(), cur.convergenceView())
                         : analysis::cycleChange(analysis::view(prev), cur.convergenceView());
      this->J.push_back(J);
    }
    std::swap(cur, done);
    doneIsPrevious = true;
    prev = {};
    if (progress) progress({k, J, wall});
    if (after(k, J, done)) {
      converged = true;
      break;
    }
  }
  keepLastCycle(std::move(done));
}

void Simulation::snapshot(PeriodicState& s) const {
  s.time = net_.time();
  s.A.clear(), s.Q.clear(), s.coupler.clear();
  for (const auto& v : net_.vessels()) s.A.push_back(v.A), s.Q.push_back(v.Q);
  for (const auto& c : net_.couplers()) s.coupler.push_back(c->state());
}

void Simulation::restore(const PeriodicState& s) {
  auto& vs = net_.vessels();
  if (s.A.size() != vs.size() || s.coupler.size() != net_.couplers().size())
    throw std::invalid_argument("checkpoint does not match the model (vessel or element count differs)");
  for (std::size_t v = 0; v < vs.size(); ++v) {
    if (s.A[v].size() != vs[v].A.size()) throw std::invalid_argument("checkpoint grid differs from the model's (dx?)");
    vs[v].A = s.A[v], vs[v].Q = s.Q[v];
  }
  for (std::size_t c = 0; c < s.coupler.size(); ++c) net_.couplers()[c]->setState(s.coupler[c]);
  net_.setTime(s.time);
  net_.stateReplaced();
}

double Simulation::warmStart(const PeriodicState& s) {
  auto& vs = net_.vessels();
  const auto& cs = net_.couplers();
  if (s.A.size() != vs.size() || s.Q.size() != vs.size())
    throw std::invalid_argument(fmt::format("the initial state has {} vessels, the model {}", s.A.size(), vs.size()));
  if (s.coupler.size() != cs.size())
    throw std::invalid_argument(fmt::format("the initial state has {} junctions, beds, ends and heart, the model {}",
                                            s.coupler.size(), cs.size()));
  for (std::size_t v = 0; v < vs.size(); ++v)
    if (s.A[v].size() != vs[v].A.size() || s.Q[v].size() != vs[v].Q.size())
      throw std::invalid_argument(
          fmt::format("vessel '{}' has {} grid nodes in the initial state, {} in the model "
                      "(another --dx, or another length)",
                      vs[v].id(), s.A[v].size(), vs[v].A.size()));
  for (std::size_t c = 0; c < cs.size(); ++c)
    if (s.coupler[c].size() != cs[c]->state().size())
      throw std::invalid_argument(fmt::format("{} has {} state values in the initial state, {} in the model",
                                              cs[c]->describe(), s.coupler[c].size(), cs[c]->state().size()));
  const double volumeModel = net_.volume();
  for (std::size_t v = 0; v < vs.size(); ++v) vs[v].A = s.A[v], vs[v].Q = s.Q[v];
  for (std::size_t c = 0; c < cs.size(); ++c) cs[c]->setState(s.coupler[c]);
  net_.setTime(0.0);
  double dP = 0, C = 0;
  std::vector<DrainGroupCoupler*> groups;
  for (const auto& c : cs)
    if (auto* g = dynamic_cast<DrainGroupCoupler*>(c.get())) {
      groups.push_back(g);
      for (const auto& b : g->beds())
        for (const auto& k : b.compartments()) C += k.C;
    }
  if (model_.heart && C > 0) {
    dP = (volumeModel - net_.volume()) / C;
    for (auto* g : groups)
      for (auto& b : g->beds()) {
        auto st = b.state();
        for (int k = 0; k < 3; ++k) st.P[k] += dP;  // one uniform shift of every bed pressure
        b.setState(st);
      }
  }
  net_.stateReplaced();
  return dP;
}

Simulation::PeriodicReport Simulation::runPeriodic(double period, int maxCycles, double tol,
                                                   const CycleProgress& progress, const PeriodicState* resume,
                                                   const CycleBoundary& atBoundary, const std::atomic<bool>* stop) {
  PeriodicReport rep;
  analysis::CycleSignals prev;
  rep.run.volumeStart = net_.volume();
  rep.run.minStep = INFINITY;
  int first = 1;
  if (resume) {
    prev = resume->previous;
    rep.J = resume->J;
    rep.cycleWallSeconds = resume->cycleWallSeconds;
    rep.run.volumeStart = resume->volumeStart;
    rep.run.steps = resume->steps;
    rep.run.nodeUpdates = resume->nodeUpdates;
    rep.run.wallSeconds = resume->wallSeconds;
    rep.run.minStep = resume->minStep;
    rep.run.maxStep = resume->maxStep;
    rep.cycles = resume->cyclesDone;
    first = resume->cyclesDone + 1;
  }
  // Samples per cycle, as run() takes them (the start, then every output interval).
  const double dtc = model_.numerics.couplingDt;
  const long long every = std::max(1LL, std::llround(model_.run.outputInterval / dtc));
  const auto samples = static_cast<std::size_t>(1 + std::llround(period / dtc) / every);
  rep.runCycles(
      first, maxCycles, std::move(prev), progress,
      [&](int, CycleRecord& cur) {
        cur.clear();
        const double t0 = net_.time();
        const RunReport r = run(
            period,
            [&](double t) {
              recordInRun(cur, t - t0);
              if (cur.samples() == 1) cur.reserve(samples);
            },
            {}, stop);
        rep.run.steps += r.steps;
        rep.run.nodeUpdates += r.nodeUpdates;
        rep.run.wallSeconds += r.wallSeconds;
        rep.run.minStep = std::min(rep.run.minStep, r.minStep);
        rep.run.maxStep = std::max(rep.run.maxStep, r.maxStep);
        return r.wallSeconds;
      },
      [&](int k, double J, const CycleRecord& done) {
        const bool last = (k > 1 && J < tol) || k == maxCycles;
        // Checkpoints only where the run goes on: a run killed while writing its final results
        // resumes from the cycle before and recomputes the last one.
        if (atBoundary && !last) {
          PeriodicState st;
          snapshot(st);
          st.cyclesDone = k;
          st.J = rep.J;
          st.cycleWallSeconds = rep.cycleWallSeconds;
          st.previous = done.convergenceSignals();
          st.volumeStart = rep.run.volumeStart;
          st.steps = rep.run.steps;
          st.nodeUpdates = rep.run.nodeUpdates;
          st.wallSeconds = rep.run.wallSeconds;
          st.minStep = rep.run.minStep;
          st.maxStep = rep.run.maxStep;
          atBoundary(st);
        }
        return k > 1 && J < tol;
      });
  rep.run.endTime = net_.time();
  rep.run.volumeEnd = net_.volume();
  rep.run.gridNodes = net_.gridNodes();
  return rep;
}

RunReport Simulation::run(double duration, const OnSample& onSample, const Progress& progress,
                          const std::atomic<bool>* stop) {
  const auto wall0 = std::chrono::steady_clock::now();
  RunReport rep;
  rep.gridNodes = net_.gridNodes();
  rep.volumeStart = net_.volume();
  rep.minStep = INFINITY;
  const double dtc = model_.numerics.couplingDt;
  const long long macro = std::llround(duration / dtc);
  const long long every = std::max(1LL, std::llround(model_.run.outputInterval / dtc));
  const double t0 = net_.time();
  // A sample's vessel sites may be recorded by the next interval (recordInRun): flushed after
  // the last one, dropped if the run ends early (its record is not read then).
  struct PendingRecord {
    Network& net;
    ~PendingRecord() { net.dropRecord(); }
  } pending{net_};
  if (onSample) onSample(net_.time());
  auto lastProgress = wall0;
  for (long long k = 1; k <= macro; ++k) {
    // Local time stepping finds each vessel's step inside its own task (no serial sweep here).
    int n = net_.localStepping() ? 0 : substeps();
    double dt = n ? dtc / n : model_.numerics.timeStep.value_or(0.0);
    if (model_.numerics.timeStep) {
      // A forced step must stay stable as the state evolves.
      const auto lim = net_.stableStep(1.0);
      if (dt > lim.dt) {
        const auto& v = net_.vessels()[lim.vessel];
        throw SimulationError(
            fmt::format("forced time step {:.6g} s became unstable at t = {:.6f} s in vessel '{}' "
                        "({}), node {}: Courant number {:.3f} > 1",
                        dt, net_.time(), v.id(), v.name(), lim.node, dt / lim.dt));
      }
    }
    if (stop && stop->load()) throw Interrupted(fmt::format("interrupted at t = {:.6f} s", net_.time()));
    const double tStart = t0 + double(k - 1) * dtc;
    if (net_.localStepping()) {
      if (transport_) transport_->begin(net_);
      const auto ir = net_.advanceInterval(dtc, model_.numerics.cfl);
      if (transport_) transport_->end(net_, tStart, dtc);
      rep.nodeUpdates += ir.nodeUpdates;
      n = ir.finestSubsteps, dt = dtc / n;  // steps and step range: the finest vessel's
    } else {
      for (int s = 0; s < n; ++s) {
        if (transport_) transport_->begin(net_);
        net_.step(dt);
        if (transport_) transport_->end(net_, tStart + double(s) * dt, dt);
        net_.setTime(tStart + double(s + 1) * dt);  // no drift from repeated addition
      }
      rep.nodeUpdates += (long long)n * rep.gridNodes;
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
  net_.flushRecord();
  rep.endTime = net_.time();
  rep.volumeEnd = net_.volume();
  rep.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (rep.steps == 0) rep.minStep = 0;
  return rep;
}

}  // namespace hemoloop::coupling
