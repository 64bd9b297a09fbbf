#include "cli/TimeToPeriodic.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>
#include <vector>

#include "analysis/CycleChange.hpp"
#include "cli/Summary.hpp"  // cycleMean
#include "coupling/CycleIteration.hpp"
#include "coupling/Simulation.hpp"
#include "coupling/VesselStepper.hpp"
#include "parallel/ScheduleSimulator.hpp"
#include "parallel/Scheduler.hpp"

namespace hemoloop::cli {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// What closeness is measured on, kept per cycle (a whole CycleRecord per cycle would be ~15 MB on
/// the whole body): every vessel's mean midpoint flow, the aortic-root pressure, LV and RV P and V.
struct Fingerprint {
  std::vector<double> meanQ;
  std::vector<double> aorticP;
  std::vector<std::vector<double>> chamber;  ///< LV P, LV V, RV P, RV V (with a heart)
};

Fingerprint fingerprint(const model::Model& m, const coupling::CycleRecord& r) {
  Fingerprint f;
  for (const auto& q : r.Q) f.meanQ.push_back(cycleMean(q[1]));
  f.aorticP = r.P.at(m.heart ? std::size_t(m.heart->aorta) : 0)[0];
  if (r.hasHeart)
    for (int c : {3, 1}) f.chamber.push_back(r.chamberP[c]), f.chamber.push_back(r.chamberV[c]);  // lv, rv
  return f;
}

/// RMS of x − r relative to r's swing (max − min), the iteration tests' measure.
double rmsOfSwing(const std::vector<double>& x, const std::vector<double>& r) {
  if (x.size() != r.size() || r.empty()) throw std::logic_error("time to periodic: cycles sampled differently");
  double e = 0;
  for (std::size_t k = 0; k < r.size(); ++k) e += (x[k] - r[k]) * (x[k] - r[k]);
  const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
  return *hi > *lo ? std::sqrt(e / double(r.size())) / (*hi - *lo) : 0.0;
}

/// The worst relative error of a against the reference: mean flows relative to max(|Q̄|, 1e-3 of
/// the largest |Q̄|) (vessels with almost no net flow would turn round-off into percent), the
/// aortic-root pressure and the P–V series relative to their swings.
double distance(const Fingerprint& a, const Fingerprint& ref) {
  double top = 0, worst = 0;
  for (double q : ref.meanQ) top = std::max(top, std::abs(q));
  for (std::size_t v = 0; v < ref.meanQ.size(); ++v)
    worst = std::max(worst, std::abs(a.meanQ[v] - ref.meanQ[v]) / std::max(std::abs(ref.meanQ[v]), 1e-3 * top));
  worst = std::max(worst, rmsOfSwing(a.aorticP, ref.aorticP));
  for (std::size_t c = 0; c < ref.chamber.size(); ++c)
    worst = std::max(worst, rmsOfSwing(a.chamber[c], ref.chamber[c]));
  return worst;
}

/// 1-based index from which every error stays below bound; 0 if the last is not.
int firstStaying(const std::vector<double>& err, double bound) {
  int k = 0;
  for (std::size_t i = err.size(); i-- > 0;) {
    if (!(err[i] < bound)) break;
    k = int(i) + 1;
  }
  return k;
}

/// A trace may stop once this many errors in a row are below the bound.
constexpr int kConfirm = 3;
bool confirmed(const std::vector<double>& err, double bound) {
  if (err.size() < std::size_t(kConfirm)) return false;
  return std::all_of(err.end() - kConfirm, err.end(), [&](double e) { return e < bound; });
}

/// `cycles` monolithic cycles on p workers; the report (its last cycle in `last`).
coupling::Simulation::PeriodicReport cycles(coupling::Simulation& s, const model::Model& m, int p, int n,
                                            const std::atomic<bool>& stop) {
  tbb::task_arena arena(p);  // the marcher's phases split into max_concurrency() chunks: p
  coupling::Simulation::PeriodicReport r;
  arena.execute([&] { r = s.runPeriodic(*m.run.period, n, 0.0, {}, nullptr, {}, &stop); });
  if (r.end == coupling::Simulation::PeriodicReport::End::Interrupted) throw coupling::Interrupted(r.error);
  if (r.end == coupling::Simulation::PeriodicReport::End::Failed) throw coupling::SimulationError(r.error);
  return r;
}

/// Seconds of one empty fork–join round on p workers (tbb::parallel_for over p chunks, static
/// partitioner, as each phase of the marcher's step), the mean over many.
double forkJoinSeconds(int p) {
  tbb::task_arena arena(p);
  double s = 0;
  arena.execute([&] {
    auto round = [p] {
      tbb::parallel_for(
          0, p, [](int) {}, tbb::static_partitioner());
    };
    for (int k = 0; k < 500; ++k) round();  // wakes the workers
    constexpr int kRounds = 20000;
    const auto t0 = Clock::now();
    for (int k = 0; k < kRounds; ++k) round();
    s = since(t0) / kRounds;
  });
  return s;
}

/// The monolithic marcher on one grid: one cycle at its periodic state measured per p, and the
/// cycle model of the header.
struct MonoModel {
  std::vector<double> measured;  ///< [p − 1] one cycle's wall seconds, p = 1 … cores
  /// Per cycle [s]: the couplers' 0D advance (colour 0), the vessels scaled to the real cycle's
  /// node updates (colour 1), the couplers' end solves (colour 2); a barrier after each colour.
  std::vector<double> tasks;
  std::vector<int> colour;
  double vesselSeconds = 0, advanceSeconds = 0, solveSeconds = 0, largestCoupler = 0;
  int couplers = 0;
  double passNodeUpdates = 0, realNodeUpdates = 0;
  double phases = 0;             ///< fork–join rounds per cycle
  double other = 0;              ///< r [s], ≥ 0
  double otherRaw = 0;           ///< T_cycle(1) − Σ tasks − phases · b(1), before clamping
  std::vector<double> forkJoin;  ///< b(p), p = 1 … cores [s]
  int gridNodes = 0, steps = 0;

  double b(int p) const {
    const int cores = int(forkJoin.size());
    if (p <= cores) return forkJoin[std::size_t(p - 1)];
    return forkJoin.back() * std::log2(double(p)) / std::log2(double(cores));
  }
  double taskMakespan(int p) const {
    parallel::ScheduleSimulator sim(tasks);
    sim.setColours(colour);
    return sim.predict(parallel::LptScheduler{}, p).makespanSeconds;
  }
  /// restSerial: r on one worker (the bound that favours the iteration) instead of r/p.
  double cycle(int p, bool restSerial = false) const {
    return taskMakespan(p) + (restSerial ? other : other / p) + phases * b(p);
  }
  /// The synchronisation per coupling step implied by the measured p-core cycle: what is left of it
  /// after the tasks' makespan and r/p (the other estimate of b, from the difference).
  double syncFromDifference(int p) const {
    return (measured[std::size_t(p - 1)] - taskMakespan(p) - other / p) / steps;
  }
};

/// Every coupler of `sim` (junctions, drain groups of beds, the heart) through one cycle at the
/// current state, as the marcher calls it (its 0D advance in the marcher's RK4 steps, then its end
/// solve), the vessels' ends frozen: seconds of its advances into `advance`, of its solves into
/// `solve`. It changes the couplers' states: the caller restores them.
void couplerPass(coupling::Simulation& sim, const model::Model& m, std::vector<double>& advance,
                 std::vector<double>& solve) {
  auto& net = sim.network();
  const auto& vs = net.vessels();
  const double dtc = m.numerics.couplingDt;
  const long long steps = std::llround(*m.run.period / dtc);
  // Local stepping: the 0D steps of the initial state's global step, one solve per interval;
  // global: an advance and a solve every sub-step.
  int advances = 1, solves = 1;
  if (net.localStepping()) {
    const coupling::Network fresh(m);
    advances = coupling::substepCount(dtc, fresh.stableStep(m.numerics.cfl).rate, m.numerics.cfl, m.numerics.timeStep);
  } else {
    advances = solves = sim.substeps();
  }
  const double ha = dtc / advances, hs = dtc / solves, t0 = net.time();
  for (const auto& e : net.couplers()) {
    auto* cp = dynamic_cast<coupling::Coupler*>(e.get());
    if (!cp) continue;  // a model boundary condition: stepped with its vessel
    const auto& ends = cp->ends();
    std::vector<coupling::EndState> at(ends.size()), out(ends.size());
    std::vector<coupling::EndInput> in(ends.size());
    double ta = 0, ts = 0;
    try {
      for (long long k = 0; k < steps; ++k) {
        const double t = t0 + double(k) * dtc;
        if (cp->dynamic()) {
          const auto c0 = Clock::now();
          for (int s = 0; s < advances; ++s) {
            for (std::size_t i = 0; i < ends.size(); ++i) {
              const auto& v = vs[std::size_t(ends[i].vessel)];
              const int n = v.endNode(ends[i].end);
              at[i] = {v.A[std::size_t(n)], v.Q[std::size_t(n)]};
            }
            cp->advance(t + double(s) * ha, ha, at);
          }
          ta += since(c0);
        }
        const auto c1 = Clock::now();
        for (int s = 0; s < solves; ++s) {
          for (std::size_t i = 0; i < ends.size(); ++i) {
            const auto& v = vs[std::size_t(ends[i].vessel)];
            in[i] = {v.outgoingInvariant(ends[i].end), v.A[std::size_t(v.endNode(ends[i].end))]};
          }
          cp->solve(t + double(s + 1) * hs, hs, in, out);
        }
        ts += since(c1);
      }
    } catch (const std::runtime_error& err) {
      throw coupling::SimulationError(
          fmt::format("time to periodic: the cost pass of {} failed: {}", cp->describe(), err.what()));
    }
    advance.push_back(ta);
    solve.push_back(ts);
  }
}

/// Every vessel of `net` alone through one cycle: a copy stepped by the marchers' own stepper in
/// the sub-steps of its own Courant limit (local time stepping) or the network's (global), its
/// coupled ends held at the incoming invariants of the start (their couplers are not in it).
/// Seconds per vessel; adds the node updates to `nodeUpdates`.
std::vector<double> vesselPass(coupling::Simulation& sim, const model::Model& m, double& nodeUpdates) {
  const auto& net = sim.network();
  const double dtc = m.numerics.couplingDt;
  const long long steps = std::llround(*m.run.period / dtc);
  const int global = net.localStepping() ? 0 : sim.substeps();
  std::vector<double> out;
  for (const auto& v : net.vessels()) {
    solvers::Vessel w = v;
    const int N = w.cells();
    double win[2];
    for (int e = 0; e < 2; ++e) {
      const int i = e == 0 ? 0 : N;
      const double s = e == 0 ? -1.0 : 1.0;
      win[e] = w.Q[std::size_t(i)] / w.A[std::size_t(i)] - s * w.gamma(i, w.A[std::size_t(i)]);
    }
    const coupling::EndSource ends[2] = {coupling::EndSource::invariant(win[0], win[0]),
                                         coupling::EndSource::invariant(win[1], win[1])};
    const double t0 = net.time();
    const auto c0 = Clock::now();
    try {
      for (long long k = 0; k < steps; ++k) {
        const double ta = t0 + double(k) * dtc;
        const int n = global
                          ? global
                          : coupling::substepCount(dtc, w.maxCharacteristicRate(), m.numerics.cfl, m.numerics.timeStep);
        coupling::advanceVessel(w, ta, dtc, ta + dtc, n, ends);
        nodeUpdates += double(n) * w.nodes();
      }
    } catch (const coupling::EndStepError& e) {
      throw coupling::SimulationError(
          fmt::format("time to periodic: the cost pass of vessel '{}' failed: {}", v.id(), e.what()));
    }
    out.push_back(since(c0));
  }
  return out;
}

/// The cycle model of `sim` at its current (periodic) state; leaves the state as it found it.
MonoModel measureMono(coupling::Simulation& sim, const model::Model& m, int cores, const std::vector<double>& forkJoin,
                      const std::atomic<bool>& stop) {
  coupling::Simulation::PeriodicState st;
  sim.snapshot(st);
  MonoModel mm;
  mm.forkJoin = forkJoin;
  mm.gridNodes = sim.network().gridNodes();
  const double dtc = m.numerics.couplingDt;
  mm.steps = int(std::llround(*m.run.period / dtc));
  const long long every = std::max(1LL, std::llround(m.run.outputInterval / dtc));
  const double samples = double(mm.steps / every + 1);
  // The marcher's parallel rounds per cycle (Network.cpp): local stepping three per coupling step
  // (0D, vessels, ends); global per sub-step two, plus the stable-step sweep and the physical
  // check per coupling step; and the recorder's per sample.
  mm.phases = sim.network().localStepping() ? 3.0 * mm.steps + samples
                                            : double(mm.steps) * (2.0 * sim.substeps() + 2.0) + samples;
  for (int p = 1; p <= cores; ++p) {
    sim.restore(st);
    const auto r = cycles(sim, m, p, 1, stop);
    mm.measured.push_back(r.run.wallSeconds);
    if (p == 1) mm.realNodeUpdates = double(r.run.nodeUpdates);
  }
  sim.restore(st);
  std::vector<double> vessel = vesselPass(sim, m, mm.passNodeUpdates);
  sim.restore(st);
  std::vector<double> advance, solve;
  couplerPass(sim, m, advance, solve);
  sim.restore(st);
  const double scale = mm.passNodeUpdates > 0 ? mm.realNodeUpdates / mm.passNodeUpdates : 1.0;
  for (double a : advance)
    if (a > 0) mm.tasks.push_back(a), mm.colour.push_back(0), mm.advanceSeconds += a;
  for (double c : vessel) mm.tasks.push_back(c * scale), mm.colour.push_back(1), mm.vesselSeconds += c * scale;
  for (double c : solve) mm.tasks.push_back(c), mm.colour.push_back(2), mm.solveSeconds += c;
  mm.couplers = int(solve.size());
  for (std::size_t c = 0; c < solve.size(); ++c) mm.largestCoupler = std::max(mm.largestCoupler, advance[c] + solve[c]);
  mm.otherRaw = mm.measured[0] - mm.vesselSeconds - mm.advanceSeconds - mm.solveSeconds - mm.phases * mm.b(1);
  mm.other = std::max(0.0, mm.otherRaw);
  return mm;
}

json monoJson(const MonoModel& mm, int pMax) {
  json sim = json::array(), pess = json::array();
  for (int p = 1; p <= pMax; ++p) sim.push_back(mm.cycle(p)), pess.push_back(mm.cycle(p, true));
  json diff = json::array();
  for (int p = 2; p <= int(mm.measured.size()); ++p) diff.push_back(mm.syncFromDifference(p));
  return {{"grid_nodes", mm.gridNodes},
          {"coupling_steps_per_cycle", mm.steps},
          {"measured_cycle_s", mm.measured},
          {"simulated_cycle_s", sim},
          {"simulated_cycle_rest_serial_s", pess},
          {"vessel_seconds", mm.vesselSeconds},
          {"coupler_advance_seconds", mm.advanceSeconds},
          {"coupler_solve_seconds", mm.solveSeconds},
          {"largest_coupler_s", mm.largestCoupler},
          {"couplers", mm.couplers},
          {"node_updates_per_cycle", mm.realNodeUpdates},
          {"cost_pass_node_update_ratio", mm.passNodeUpdates > 0 ? mm.realNodeUpdates / mm.passNodeUpdates : 0.0},
          {"other_s", mm.other},
          {"other_unclamped_s", mm.otherRaw},
          {"fork_join_rounds_per_cycle", mm.phases},
          {"fork_join_s", mm.forkJoin},
          {"sync_per_coupling_step_s", mm.forkJoin.size() >= 2 ? mm.phases * mm.forkJoin[1] / mm.steps : 0.0},
          {"sync_per_coupling_step_from_difference_s", diff}};
}

/// The coarse grid's periodic state interpolated linearly onto `fine`'s grids (its 0D states as
/// they are), as the marcher's warm start.
coupling::Simulation::PeriodicState interpolated(coupling::Simulation::PeriodicState ps, coupling::Simulation& fine) {
  const auto& net = fine.network();
  for (std::size_t v = 0; v < net.vessels().size(); ++v) {
    const std::size_t nf = net.vessels()[v].A.size(), nc = ps.A[v].size();
    std::vector<double> A(nf), Q(nf);
    for (std::size_t i = 0; i < nf; ++i) {
      const double x = nf > 1 ? double(i) * double(nc - 1) / double(nf - 1) : 0.0;
      const std::size_t k = std::min(std::size_t(x), nc - 2);
      const double f = x - double(k);
      A[i] = (1 - f) * ps.A[v][k] + f * ps.A[v][k + 1];
      Q[i] = (1 - f) * ps.Q[v][k] + f * ps.Q[v][k + 1];
    }
    ps.A[v] = std::move(A), ps.Q[v] = std::move(Q);
  }
  return ps;
}

json nullable(std::optional<double> v) { return v ? json(*v) : json(); }
std::string csvValue(std::optional<double> v) { return v ? fmt::format("{:.6g}", *v) : std::string(); }

}  // namespace

json timeToPeriodic(const model::Model& model, const TimeToPeriodicOptions& opt, const std::atomic<bool>& stop,
                    std::string& csv) {
  if (opt.cores < 2) throw std::invalid_argument("--time-to-periodic needs --cores 2 or more (the p = 2 measurement)");
  if (!model.run.period) throw std::invalid_argument("--time-to-periodic needs a periodic model (run.period_s)");
  auto say = [&](const std::string& s) {
    if (!opt.quiet) std::cerr << s << std::flush;
  };
  // Every coupling sample recorded: the iteration's warm start needs it, and the closeness of the
  // two marchers is compared sample by sample.
  model::Model m = model;
  m.run.outputInterval = m.numerics.couplingDt;
  const int P = opt.cores;

  std::vector<double> forkJoin;
  for (int p = 1; p <= P; ++p) forkJoin.push_back(forkJoinSeconds(p));

  // The reference: the monolithic marcher from the model's start to J < referenceTol.
  say(fmt::format("time to periodic: the monolithic reference to J < {:g} (p = {})\n", opt.referenceTol, P));
  coupling::Simulation ref(m);
  std::vector<Fingerprint> prints;
  std::vector<double> refWall, refJ;
  analysis::CycleSignals prev;
  bool refConverged = false;
  for (int k = 1; k <= opt.maxCycles; ++k) {
    const auto r = cycles(ref, m, P, 1, stop);
    auto sig = r.last.convergenceSignals();
    refJ.push_back(k > 1 ? analysis::cycleChange(prev, sig) : NAN);
    prev = std::move(sig);
    prints.push_back(fingerprint(m, r.last));
    refWall.push_back(r.run.wallSeconds);
    if (k > 1 && refJ.back() < opt.referenceTol) {
      refConverged = true;
      break;
    }
  }
  const Fingerprint& periodic = prints.back();
  std::vector<double> monoErr;
  for (const auto& f : prints) monoErr.push_back(distance(f, periodic));
  // The last cycle is the reference itself (error 0): a count needs the cycles before it to agree.
  const int nMono = firstStaying(monoErr, opt.closeness);
  say(fmt::format("  {} cycles (J {:.3g}); within {:g} % from cycle {}\n", prints.size(), refJ.back(),
                  100 * opt.closeness, nMono));
  const MonoModel mono = measureMono(ref, m, P, forkJoin, stop);

  // The two-level start.
  model::Model mc = m;
  std::optional<coupling::Simulation> coarse;
  coupling::Simulation::PeriodicState coarseState;
  coupling::CycleRecord coarseLast;
  int nCoarse = 0;
  std::optional<MonoModel> coarseMono;
  if (opt.coarseDx > 0) {
    mc.numerics.dx = opt.coarseDx;
    coarse.emplace(mc);
    analysis::CycleSignals cp;
    constexpr int kCoarseCycles = 60;  // as `run --coarse-start`
    constexpr double kCoarseTol = 1e-3;
    for (int k = 1; k <= kCoarseCycles; ++k) {
      auto r = cycles(*coarse, mc, P, 1, stop);
      auto sig = r.last.convergenceSignals();
      const double J = k > 1 ? analysis::cycleChange(cp, sig) : NAN;
      cp = std::move(sig);
      nCoarse = k;
      coarseLast = std::move(r.last);
      if (k > 1 && J < kCoarseTol) break;
    }
    coarse->snapshot(coarseState);
    say(fmt::format("  coarse start: dx {:g} mm, {} nodes, {} cycles\n", opt.coarseDx * 1e3,
                    coarse->network().gridNodes(), nCoarse));
    coarseMono = measureMono(*coarse, mc, P, forkJoin, stop);
  }
  auto coarseSeconds = [&](int p, bool measured) -> double {
    if (!coarseMono) return 0.0;
    return nCoarse * (measured ? coarseMono->measured[std::size_t(p - 1)] : coarseMono->cycle(p));
  };

  // The marcher from the coarse start.
  std::vector<double> monoCoarseErr;
  int nMonoCoarse = 0;
  if (coarse) {
    coupling::Simulation warm(m);
    warm.warmStart(interpolated(coarseState, warm));
    for (int k = 1; k <= opt.maxCycles && !confirmed(monoCoarseErr, opt.closeness); ++k)
      monoCoarseErr.push_back(distance(fingerprint(m, cycles(warm, m, P, 1, stop).last), periodic));
    nMonoCoarse = firstStaying(monoCoarseErr, opt.closeness);
    say(fmt::format("  monolithic from the coarse start: within {:g} % from cycle {}\n", 100 * opt.closeness,
                    nMonoCoarse));
  }

  // The iteration.
  auto iteration = [&](int p) {
    coupling::IterationOptions io{opt.scheduler, p, opt.split};
    io.acceleration.method = opt.acceleration;
    io.ordering = opt.ordering;
    auto it = std::make_unique<coupling::CycleIteration>(m, io);
    if (coarse) {
      coarse->restore(coarseState);
      it->startFrom(coarse->network(), coarseLast);
    }
    return it;
  };
  std::vector<double> iterErr, iterWall;
  {
    auto it = iteration(P);
    for (int k = 1; k <= opt.maxIterations && !confirmed(iterErr, opt.closeness); ++k) {
      if (stop.load()) throw coupling::Interrupted("interrupted between iterations");
      coupling::CycleRecord rec;
      const auto t0 = Clock::now();
      (void)it->iterate(&rec);
      iterWall.push_back(since(t0));
      iterErr.push_back(distance(fingerprint(m, rec), periodic));
      say(fmt::format("  iteration {:3d}: worst error {:.3f} %\n", k, 100 * iterErr.back()));
    }
  }
  const int nIter = firstStaying(iterErr, opt.closeness);
  std::vector<double> iterMeasured;
  std::optional<parallel::ScheduleSimulator> iterSim;
  std::vector<int> colours;
  double iterSerial = 0, iterTasks = 0;
  for (int p = 1; p <= P; ++p) {
    auto it = iteration(p);
    // As a run iterates (CycleIteration::runPeriodic: each iteration recorded, J after it); the
    // last iteration's wall time and task times are kept (the first plans from estimates).
    const auto r = it->runPeriodic(std::max(1, opt.timedIterations), 0.0, {}, &stop);
    if (r.end == coupling::Simulation::PeriodicReport::End::Interrupted) throw coupling::Interrupted(r.error);
    if (r.end == coupling::Simulation::PeriodicReport::End::Failed) throw coupling::SimulationError(r.error);
    const double wall = r.cycleWallSeconds.back();
    const coupling::IterationTiming& last = it->timings().back();
    iterMeasured.push_back(wall);
    if (p == 1) {
      iterSim.emplace(parallel::ScheduleSimulator::fromReport(last.report));
      colours = it->colours();
      iterSerial = std::max(0.0, wall - last.report.makespanSeconds);
      iterTasks = iterSim->serialSeconds();
    }
  }
  iterSim->setColours(colours);
  const auto sched = parallel::makeScheduler(opt.scheduler);
  auto iterSimulated = [&](int p) { return iterSim->predict(*sched, p).makespanSeconds + iterSerial; };

  // The curves. At p ≤ cores measured; beyond simulated, the marcher's rest r as r/p, and as r
  // serial ("rest_serial": the bound that favours the iteration).
  json c = {{"p", json::array()},
            {"measured", json::array()},
            {"iteration_s", json::array()},
            {"monolithic_s", json::array()},
            {"monolithic_coarse_start_s", json::array()},
            {"monolithic_rest_serial_s", json::array()},
            {"monolithic_coarse_start_rest_serial_s", json::array()},
            {"iteration_simulated_s", json::array()},
            {"monolithic_simulated_s", json::array()},
            {"monolithic_coarse_start_simulated_s", json::array()}};
  csv =
      "p,measured,iteration_s,monolithic_s,monolithic_coarse_start_s,monolithic_rest_serial_s,"
      "monolithic_coarse_start_rest_serial_s,iteration_simulated_s,monolithic_simulated_s,"
      "monolithic_coarse_start_simulated_s\n";
  struct Answer {
    std::optional<int> from;
    bool staysAhead = true;
    void see(int p, std::optional<double> ti, std::optional<double> a, std::optional<double> b) {
      std::optional<double> best = a;
      if (b && (!best || *b < *best)) best = b;
      if (!ti || !best) return;
      if (*ti < *best) {
        if (!from) from = p;
      } else if (from) {
        staysAhead = false;
      }
    }
    json toJson() const {
      return {{"from_p", from ? json(*from) : json()}, {"stays_ahead_to_p_max", from ? json(staysAhead) : json()}};
    }
  } answer, answerSerial;
  json iterSimArr = json::array();
  for (int p = 1; p <= opt.pMax; ++p) {
    const bool measured = p <= P;
    std::optional<double> ti, tm, tmc, tmR, tmcR, tiS, tmS, tmcS;
    const double monoCycle = measured ? mono.measured[std::size_t(p - 1)] : mono.cycle(p);
    const double monoCycleR = measured ? monoCycle : mono.cycle(p, true);
    const double coarseR = !coarseMono ? 0.0 : measured ? coarseSeconds(p, true) : nCoarse * coarseMono->cycle(p, true);
    if (nIter > 0) {
      ti = coarseSeconds(p, measured) + nIter * (measured ? iterMeasured[std::size_t(p - 1)] : iterSimulated(p));
      tiS = coarseSeconds(p, false) + nIter * iterSimulated(p);
    }
    if (nMono > 0) tm = nMono * monoCycle, tmR = nMono * monoCycleR, tmS = nMono * mono.cycle(p);
    if (nMonoCoarse > 0) {
      tmc = coarseSeconds(p, measured) + nMonoCoarse * monoCycle;
      tmcR = coarseR + nMonoCoarse * monoCycleR;
      tmcS = coarseSeconds(p, false) + nMonoCoarse * mono.cycle(p);
    }
    iterSimArr.push_back(iterSimulated(p));
    answer.see(p, ti, tm, tmc);
    answerSerial.see(p, ti, tmR, tmcR);
    c["p"].push_back(p), c["measured"].push_back(measured), c["iteration_s"].push_back(nullable(ti));
    c["monolithic_s"].push_back(nullable(tm)), c["monolithic_coarse_start_s"].push_back(nullable(tmc));
    c["monolithic_rest_serial_s"].push_back(nullable(tmR));
    c["monolithic_coarse_start_rest_serial_s"].push_back(nullable(tmcR));
    c["iteration_simulated_s"].push_back(nullable(tiS)), c["monolithic_simulated_s"].push_back(nullable(tmS));
    c["monolithic_coarse_start_simulated_s"].push_back(nullable(tmcS));
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", p, measured ? 1 : 0, csvValue(ti), csvValue(tm),
                       csvValue(tmc), csvValue(tmR), csvValue(tmcR), csvValue(tiS), csvValue(tmS), csvValue(tmcS));
  }

  json out = {
      {"closeness", opt.closeness},
      {"criteria",
       "worst of: every vessel's mean midpoint flow (relative to max(|mean Q|, 1e-3 of the largest)), the aortic-root "
       "pressure RMS and, with a heart, LV and RV pressure and volume RMS (relative to their swings), against the "
       "monolithic periodic state"},
      {"cores_measured", P},
      {"iteration",
       {{"scheduler", opt.scheduler},
        {"split", opt.split},
        {"acceleration", opt.acceleration},
        {"ordering", opt.ordering},
        {"iterations_to_closeness", nIter > 0 ? json(nIter) : json()},
        {"traced_iterations", iterErr.size()},
        {"worst_error", iterErr},
        {"trace_wall_s", iterWall},
        {"measured_iteration_s", iterMeasured},
        {"simulated_iteration_s", iterSimArr},
        {"task_seconds", iterTasks},
        {"serial_s", iterSerial}}},
      {"monolithic", monoJson(mono, opt.pMax)},
      {"reference",
       {{"cycles", prints.size()},
        {"J", refJ.size() > 1 ? json(refJ.back()) : json()},
        {"tolerance", opt.referenceTol},
        {"converged", refConverged},
        {"cycles_to_closeness", nMono > 0 ? json(nMono) : json()},
        {"worst_error", monoErr},
        {"wall_s", refWall}}},
      {"curves", c}};
  if (coarse) {
    out["coarse_start"] = monoJson(*coarseMono, opt.pMax);
    out["coarse_start"]["dx"] = opt.coarseDx;
    out["coarse_start"]["cycles"] = nCoarse;
    out["monolithic"]["cycles_to_closeness_from_coarse_start"] = nMonoCoarse > 0 ? json(nMonoCoarse) : json();
    out["monolithic"]["worst_error_from_coarse_start"] = monoCoarseErr;
  }
  out["monolithic"]["cycles_to_closeness"] = nMono > 0 ? json(nMono) : json();
  const json a = answer.toJson(), as = answerSerial.toJson();
  out["answer"] = {{"iteration_beats_monolithic_from_p", a["from_p"]},
                   {"stays_ahead_to_p_max", a["stays_ahead_to_p_max"]},
                   {"iteration_beats_monolithic_from_p_rest_serial", as["from_p"]},
                   {"stays_ahead_to_p_max_rest_serial", as["stays_ahead_to_p_max"]},
                   {"against", coarse ? "the faster of the monolithic marcher from the model's start and from the "
                                        "coarse start, at each p"
                                      : "the monolithic marcher from the model's start"}};
  return out;
}

}  // namespace hemoloop::cli
