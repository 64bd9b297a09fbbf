#include "cli/RunCommand.hpp"

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <thread>

#include <tbb/global_control.h>

#include "coupling/CycleIteration.hpp"
#include "coupling/Simulation.hpp"
#include "cli/ReportCommand.hpp"
#include "cli/Summary.hpp"
#include "cli/ScalingCommand.hpp"
#include "io/CycleCsv.hpp"
#include "io/Hdf5Results.hpp"
#include "io/Checkpoint.hpp"
#include "io/JsonFile.hpp"
#include "io/ProbeCsvWriter.hpp"
#include "model/ModelLoader.hpp"
#include "analysis/PlausibleState.hpp"

namespace hemoloop::cli {

namespace fs = std::filesystem;
using nlohmann::json;

std::string defaultModelPath() {
  const char* env = std::getenv("HEMOLOOP_MODELS");
  const fs::path dir = env ? fs::path(env) : fs::path(HEMOLOOP_SOURCE_DIR) / "models";
  for (const char* name : {"whole_body.json", "benchmarks/single_pulse.json"})
    if (fs::exists(dir / name)) return (dir / name).string();
  return (dir / "whole_body.json").string();
}

namespace {

/// Running statistics of one probe's signals.
struct Stats {
  double minP = INFINITY, maxP = -INFINITY, sumP = 0, minQ = INFINITY, maxQ = -INFINITY, sumQ = 0;
  long n = 0;
  void add(const coupling::ProbeValue& v) {
    minP = std::min(minP, v.P), maxP = std::max(maxP, v.P), sumP += v.P;
    minQ = std::min(minQ, v.Q), maxQ = std::max(maxQ, v.Q), sumQ += v.Q;
    ++n;
  }
};

class StatsSink final : public coupling::ProbeSink {
 public:
  StatsSink(coupling::ProbeSink& next, std::size_t n) : next_(next), stats(n) {}
  void sample(double t, const std::vector<coupling::ProbeValue>& v) override {
    next_.sample(t, v);
    for (std::size_t i = 0; i < v.size(); ++i) stats[i].add(v[i]);
  }
  coupling::ProbeSink& next_;
  std::vector<Stats> stats;
};

/// Node updates per simulated second at the initial state: every vessel at its own stable step
/// (local time stepping) or all at the network's smallest (global).
double nodeUpdatesPerSecond(const coupling::Network& net, const model::Model& m) {
  const double dtc = m.numerics.couplingDt, cfl = m.numerics.cfl;
  const bool local = m.numerics.timeStepping == model::Numerics::TimeStepping::Local;
  double rateMax = 0, updates = 0;
  for (const auto& v : net.vessels()) rateMax = std::max(rateMax, v.maxCharacteristicRate());
  for (const auto& v : net.vessels())
    updates += v.nodes() * std::ceil(dtc * (local ? v.maxCharacteristicRate() : rateMax) / cfl - 1e-9);
  return updates / dtc;
}

/// The cycle's findings a physiologist would reject (analysis/PlausibleState.hpp).
std::vector<analysis::StateFinding> cycleFindings(const model::Model& m, const coupling::CycleRecord& c) {
  std::vector<analysis::VesselCycleView> views;
  double qMax = 0;
  for (std::size_t v = 0; v < m.vessels.size() && v < c.Q.size(); ++v) {
    const auto& spec = m.vessels[v];
    auto area = [&](double f) {
      const double r = spec.radiusIn + (spec.radiusOut - spec.radiusIn) * f;
      return M_PI * r * r;
    };
    views.push_back({spec.id, c.P[v], c.Q[v], c.A[v], {area(0.0), area(0.5), area(1.0)}});
    for (const auto& q : c.Q[v]) {
      double s = 0;
      for (double x : q) s += x;
      if (!q.empty()) qMax = std::max(qMax, std::abs(s / static_cast<double>(q.size())));
    }
  }
  return analysis::implausibleStates(c.t, views, 1e-3 * qMax);
}

std::atomic<bool> gStop{false};
extern "C" void onStopSignal(int) { gStop.store(true); }

}  // namespace

int runCommand(const RunOptions& optIn) {
  RunOptions opt = optIn;
  // --resume DIR: the options and model of the run that wrote the checkpoint.
  std::optional<coupling::Simulation::PeriodicState> resumeState;
  if (!opt.resume.empty()) {
    json info;
    try {
      resumeState = io::readCheckpoint(opt.resume, info);
    } catch (const io::OutputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 4;
    }
    opt.out = opt.resume;
    opt.model = info.value("model_file", "");
    if (info.contains("dx")) opt.dx = info["dx"].get<double>();
    if (info.contains("cfl")) opt.cfl = info["cfl"].get<double>();
    if (info.contains("time_stepping")) opt.timeStepping = info["time_stepping"].get<std::string>();
    if (info.contains("tolerance")) opt.tolerance = info["tolerance"].get<double>();
    if (info.contains("cycles")) opt.cycles = info["cycles"].get<int>();
    opt.checkpointEvery = info.value("checkpoint_every", opt.checkpointEvery);
    if (!opt.quiet)
      std::cerr << fmt::format("hemoloop: resuming {} from its checkpoint after cycle {}\n", opt.resume, resumeState->cyclesDone);
  }
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
  const std::string file = opt.model.empty() ? defaultModelPath() : opt.model;
  model::Model m;
  const char* stepping = "global";
  try {
    m = model::loadModelFile(file);
    model::RunOverrides over{opt.dx, opt.cfl, opt.duration, opt.tolerance, opt.cycles, std::nullopt};
    if (!opt.timeStepping.empty())
      over.timeStepping =
          opt.timeStepping == "local" ? model::Numerics::TimeStepping::Local : model::Numerics::TimeStepping::Global;
    model::applyRunOverrides(m, over);
    if (m.numerics.timeStepping == model::Numerics::TimeStepping::Local) stepping = "local";
    if (opt.strict) model::throwIfWarnings(m);
    if (!m.warnings.empty()) std::cerr << model::formatWarnings(m) << "\n";
  } catch (const model::ModelError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  const int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));

  try {
    io::prepareOutputDirectory(opt.out);
  } catch (const io::OutputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 4;
  }

  std::optional<coupling::Simulation> sim;
  try {
    sim.emplace(m);
    if (resumeState) sim->restore(*resumeState);
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  if (!opt.quiet) {
    // What the run will cost, before it starts: ~10 ns per node update and core, all in (measured
    // on the built-in body, README "Performance"); a rough guide, not a promise.
    constexpr double kSecondsPerNodeUpdate = 1e-8;
    const double rate = nodeUpdatesPerSecond(sim->network(), m);
    const double simulated = m.run.period && !opt.duration ? *m.run.period : m.run.duration;
    std::cerr << fmt::format("  grid: {} nodes (dx <= {:g} mm), {} time stepping: about {:.3g} M node updates per "
                             "simulated second, roughly {:.2g} s of computing per {} on {} thread{}\n",
                             sim->network().gridNodes(), m.numerics.dx * 1e3, stepping, rate / 1e6,
                             rate * simulated * kSecondsPerNodeUpdate / threads,
                             m.run.period && !opt.duration ? "cycle" : "run", threads, threads == 1 ? "" : "s");
  }

  std::optional<coupling::CycleIteration> iteration;
  if (opt.coupling == "iteration") {
    if (!m.run.period || opt.duration || !opt.resume.empty()) {
      std::cerr << "error: --coupling iteration needs a periodic run (run.period_s, no --duration, no --resume)\n";
      return 1;
    }
    try {
      iteration.emplace(m, coupling::IterationOptions{opt.scheduler, threads, opt.split, opt.relaxation, opt.exchange,
                                                      opt.volumeCorrection});
    } catch (const std::invalid_argument& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
  }
  std::vector<std::string> names;
  for (const auto& p : m.probes) names.push_back(p.name);
  json summary = {{"model", m.name}, {"model_file", fs::absolute(file).string()}, {"coupling", "monolithic"},
                  {"threads", threads}};
  int code = 0;
  json runWarnings = json::array();  // implausible results, found after the run (analysis/PlausibleState.hpp)
  try {
    io::ProbeCsvWriter csv((fs::path(opt.out) / "probes.csv").string(), names);
    StatsSink stats(csv, names.size());
    if (!opt.quiet)
      std::cerr << fmt::format("hemoloop: {} ({} vessels), {:g} s simulated, output in {}/\n", m.name, m.vessels.size(),
                               m.run.duration, opt.out);
    coupling::RunReport rep;
    std::string failure;
    const bool periodic = m.run.period.has_value() && !opt.duration;  // --duration: a fixed-length run
    try {
      if (periodic) {
        // The iteration passes information one subsystem per iteration, so it needs many more
        // iterations than the time march needs cycles (whole body: ~80 to J < 0.05): without
        // --cycles it may take up to kIterationLimit.
        constexpr int kIterationLimit = 300;
        const int maxCycles = iteration && !opt.cycles ? std::max(m.run.cycles.value_or(30), kIterationLimit)
                                                       : m.run.cycles.value_or(30);
        if (!opt.quiet)
          std::cerr << fmt::format("  periodic run: period {:g} s, at most {} {}, stop at J < {:g}\n", *m.run.period,
                                   maxCycles, iteration ? "iterations" : "cycles", m.run.tolerance);
        double wallSoFar = 0;
        // What a resumed run needs to be the same run; the state itself goes to checkpoint.bin.
        const json checkpointInfo = {{"model_file", fs::absolute(file).string()}, {"dx", m.numerics.dx},
                                     {"cfl", m.numerics.cfl}, {"time_stepping", stepping},
                                     {"tolerance", m.run.tolerance}, {"cycles", maxCycles},
                                     {"checkpoint_every", opt.checkpointEvery}};
        std::optional<coupling::Simulation::PeriodicState> lastBoundary;
        coupling::Simulation::PeriodicReport pr;
        auto onCycle = [&](const coupling::Simulation::CycleInfo& c) {
          wallSoFar += c.wallSeconds;
          if (opt.quiet) return;
          const double left = (maxCycles - c.cycle) * wallSoFar / c.cycle;
          // The iteration does not conserve volume by itself: show its drift and the correction.
          const std::string vol =
              iteration ? fmt::format("  V = {:.2f} ml (dP = {:+.3g} Pa)", iteration->timings().back().volume * 1e6,
                                      iteration->timings().back().volumeShift)
                        : std::string();
          std::cerr << fmt::format("  cycle {:3d}  J = {:<10}  {:.2f} s  (at most {:.0f} s left){}\n", c.cycle,
                                   std::isnan(c.J) ? std::string("-") : fmt::format("{:.3e}", c.J), c.wallSeconds, left,
                                   vol);
        };
        try {
          if (iteration) {
            // --coupling iteration (eq. 25): the same report, so everything below is shared.
            pr = iteration->runPeriodic(maxCycles, m.run.tolerance, onCycle);
            summary["coupling"] = "iteration";
            summary["parallel"] = iterationTimingsJson(*iteration);
          } else
          pr = sim->runPeriodic(*m.run.period, maxCycles, m.run.tolerance, onCycle, resumeState ? &*resumeState : nullptr, [&](const coupling::Simulation::PeriodicState& st) {
            lastBoundary = st;
            if (opt.checkpointEvery > 0 && st.cyclesDone % opt.checkpointEvery == 0)
              io::writeCheckpoint(opt.out, st, checkpointInfo);
          }, &gStop);
        } catch (const coupling::Interrupted& e) {
          if (lastBoundary) io::writeCheckpoint(opt.out, *lastBoundary, checkpointInfo);
          std::cerr << fmt::format("\nhemoloop: {}; {}. Continue with: hemoloop run --resume {}\n", e.what(),
                                   lastBoundary ? fmt::format("checkpoint after cycle {} written", lastBoundary->cyclesDone)
                                                : std::string("no whole cycle yet, nothing to resume"),
                                   opt.out);
          return 130;
        }
        rep = pr.run;
        for (std::size_t k = 0; k < pr.lastTimes.size(); ++k) stats.sample(pr.lastTimes[k], pr.lastProbes[k]);
        summary.update(periodicSummary(m, pr));
        for (const auto& f : cycleFindings(m, pr.last)) {
          runWarnings.push_back({{"vessel", f.vessel}, {"site", f.site}, {"t_s", f.t}, {"message", f.message}});
          if (!opt.quiet) std::cerr << "  warning: last cycle: " << f.message << "\n";
        }
        summary["tolerance"] = m.run.tolerance;
        summary["period_s"] = *m.run.period;
        summary["probes_csv_holds"] = "last cycle, t_s from its start";
        io::ResultsMeta meta;
        meta.model = m.name;
        for (const auto& v : m.vessels) meta.vesselIds.push_back(v.id), meta.vesselNames.push_back(v.name);
        for (const auto& b : m.beds) meta.bedIds.push_back(b.id);
        if (m.heart)
          for (const auto& c : m.heart->compartments) meta.pulmonaryIds.push_back(c.id);
        meta.J = pr.J;
        io::writeResultsHdf5((fs::path(opt.out) / "results.h5").string(), pr.last, meta);
        if (!m.beds.empty()) io::writeBedsCsv((fs::path(opt.out) / "beds.csv").string(), pr.last, meta.bedIds);
        if (pr.last.hasHeart) io::writeHeartCsv((fs::path(opt.out) / "heart.csv").string(), pr.last, meta.pulmonaryIds);
      } else {
        rep = sim->run(m.run.duration, &stats, [&](double t, double T) {
          if (!opt.quiet) std::cerr << fmt::format("\r  t = {:.4f} / {:.4f} s", t, T) << std::flush;
        });
        if (!opt.quiet) std::cerr << "\n";
        summary["probes_csv_holds"] = "whole run";
      }
    } catch (const coupling::SimulationError& e) {
      failure = e.what();
      code = 3;
    }
    csv.close();
    summary["status"] = code == 0 ? "completed" : "failed";
    if (code != 0) summary["error"] = failure;
    summary["simulated_seconds"] = sim->network().time();
    summary["grid_nodes"] = sim->network().gridNodes();
    summary["time_steps"] = rep.steps;
    summary["time_stepping"] = stepping;
    summary["node_updates"] = rep.nodeUpdates;
    summary["time_step_s"] = rep.maxStep;
    summary["time_step_range_s"] = {{"min", rep.minStep}, {"max", rep.maxStep}};
    summary["coupling_dt_s"] = m.numerics.couplingDt;
    if (!summary.contains("wall_seconds")) summary["wall_seconds"] = rep.wallSeconds;
    summary["blood_volume_ml"] = {{"start", rep.volumeStart * 1e6}, {"end", rep.volumeEnd * 1e6}};
    json probes = json::object();
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto& s = stats.stats[i];
      if (s.n == 0) continue;
      probes[names[i]] = {{"vessel", m.vessels[m.probes[i].vessel].id}, {"x_m", m.probes[i].x},
                          {"P_min_Pa", s.minP}, {"P_max_Pa", s.maxP}, {"P_mean_Pa", s.sumP / s.n},
                          {"Q_min_m3_s", s.minQ}, {"Q_max_m3_s", s.maxQ}, {"Q_mean_m3_s", s.sumQ / s.n}};
    }
    summary["probes"] = probes;
    if (!periodic) {
      // Fixed-length runs keep no cycle record: the probes' pressure extremes are judged.
      const analysis::StateLimits lim;
      for (std::size_t i = 0; i < names.size(); ++i) {
        const auto& st = stats.stats[i];
        if (st.n == 0 || (st.minP >= lim.pMinPa && st.maxP <= lim.pMaxPa)) continue;
        const std::string msg = fmt::format("probe '{}': P from {:.0f} to {:.0f} mmHg, outside {:g} to {:g} mmHg", names[i],
                                            st.minP / 133.322, st.maxP / 133.322, lim.pMinPa / 133.322, lim.pMaxPa / 133.322);
        runWarnings.push_back({{"probe", names[i]}, {"message", msg}});
        if (!opt.quiet) std::cerr << "  warning: " << msg << "\n";
      }
    }
    summary["warnings"] = runWarnings;
    json modelWarnings = json::array();
    for (const auto& w : m.warnings) modelWarnings.push_back({{"path", w.path}, {"message", w.message}});
    summary["model_warnings"] = modelWarnings;
    if (iteration) summary["simulated_seconds"] = iteration->iterations() * iteration->period();
    if (!m.metadata.is_null()) summary["metadata"] = m.metadata;
    io::writeJsonAtomically((fs::path(opt.out) / "summary.json").string(), summary);
    if (code != 0) {
      std::cerr << "\nerror: " << failure << "\n(results up to the failure are in " << opt.out << "/)\n";
      if (!m.warnings.empty())
        std::cerr << fmt::format("note: the model has {} plausibility warning{} (printed before the run): a value in the "
                                 "wrong unit is a likely cause\n", m.warnings.size(), m.warnings.size() == 1 ? "" : "s");
      writeRunReport(opt.out, opt.quiet);  // DIR/report.html of what there is; the exit code stays the run's
      return code;
    }
  } catch (const io::OutputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 4;
  }
  if (!writeRunReport(opt.out, opt.quiet)) return 4;  // DIR/report.html; a failure is printed, the results stay
  if (!opt.quiet) std::cerr << fmt::format("done: {}/probes.csv, {}/summary.json\n", opt.out, opt.out);
  return 0;
}

}  // namespace hemoloop::cli
