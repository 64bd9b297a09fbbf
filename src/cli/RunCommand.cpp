#include "cli/RunCommand.hpp"
#include "cli/TransportRun.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <tbb/global_control.h>

#include "coupling/CycleIteration.hpp"
#include "coupling/VesselStepper.hpp"
#include "coupling/Simulation.hpp"
#include "cli/ReportCommand.hpp"
#include "cli/RunFolder.hpp"
#include "cli/StopSignal.hpp"
#include "cli/Summary.hpp"
#include "cli/ScalingCommand.hpp"
#include "io/CycleCsv.hpp"
#include "io/Hdf5Results.hpp"
#include "io/Checkpoint.hpp"
#include "io/JsonFile.hpp"
#include "io/ProbeCsvWriter.hpp"
#include "model/ModelLoader.hpp"
#include "analysis/PlausibleState.hpp"
#include "physics/Units.hpp"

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

/// Every sample into the statistics, every `every`-th (from the first) into probes.csv.
class StatsSink final : public coupling::ProbeSink {
 public:
  StatsSink(coupling::ProbeSink& next, std::size_t n, std::size_t every)
      : next_(next), stats(n), every_(std::max<std::size_t>(every, 1)) {}
  void sample(double t, const std::vector<coupling::ProbeValue>& v) override {
    if (count_++ % every_ == 0) next_.sample(t, v);
    for (std::size_t i = 0; i < v.size(); ++i) stats[i].add(v[i]);
  }
  coupling::ProbeSink& next_;
  std::vector<Stats> stats;

 private:
  std::size_t every_, count_ = 0;
};

/// The CSVs' stride over the recorded samples (run.csv_interval_s / run.output_interval_s).
std::size_t csvEvery(const model::Model& m) {
  return m.run.csvInterval > 0 ? std::size_t(std::llround(m.run.csvInterval / m.run.outputInterval)) : 1;
}

/// Node updates per simulated second at the initial state: every vessel at its own stable step
/// (local time stepping) or all at the network's smallest (global).
double nodeUpdatesPerSecond(const coupling::Network& net, const model::Model& m) {
  const double dtc = m.numerics.couplingDt, cfl = m.numerics.cfl;
  const bool local = m.numerics.timeStepping == model::Numerics::TimeStepping::Local;
  double rateMax = 0, updates = 0;
  for (const auto& v : net.vessels()) rateMax = std::max(rateMax, v.maxCharacteristicRate());
  for (const auto& v : net.vessels())
    updates += v.nodes() * coupling::substepCount(dtc, local ? v.maxCharacteristicRate() : rateMax, cfl, std::nullopt);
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

/// The bytes of the model file (hashed into the checkpoint); "" if unreadable (the loader then
/// says why).
std::string fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string hex(std::uint64_t h) { return fmt::format("{:016x}", h); }

/// A value of the checkpoint's description, of the type and range the command line accepts.
double resumedNumber(const json& info, const char* key, double lo, double hi) {
  const auto it = info.find(key);
  if (it == info.end() || !it->is_number())
    throw io::OutputError(fmt::format("checkpoint: '{}' is missing or not a number", key));
  const double x = it->get<double>();
  if (!(x >= lo && x <= hi))
    throw io::OutputError(fmt::format("checkpoint: '{}' = {:g} is outside [{:g}, {:g}]", key, x, lo, hi));
  return x;
}
std::string resumedText(const json& info, const char* key) {
  const auto it = info.find(key);
  if (it == info.end() || !it->is_string())
    throw io::OutputError(fmt::format("checkpoint: '{}' is missing or not text", key));
  return it->get<std::string>();
}

bool samePath(const std::string& a, const std::string& b) {
  std::error_code e1, e2;
  return fs::weakly_canonical(a, e1) == fs::weakly_canonical(b, e2);
}

/// --resume DIR: the options given with it must be the checkpoint's (or not change the
/// computation: --threads, --quiet); returns the refusal, or "".
std::string checkResumeOptions(const RunOptions& opt, const json& info) {
  auto differs = [](const std::string& name, const std::string& given, const std::string& was) {
    return fmt::format("{} {} differs from the checkpoint's {}: a resumed run continues with its own model and options",
                       name, given, was);
  };
  for (const auto& name : opt.given) {
    if (name == "--resume" || name == "--threads" || name == "--quiet" || name == "--strict") continue;
    if (name == "model") {
      if (!samePath(opt.model, resumedText(info, "model_file")))
        return differs("the model file", opt.model, resumedText(info, "model_file"));
    } else if (name == "--out") {
      if (!samePath(opt.out, opt.resume)) return differs("--out", opt.out, opt.resume);
    } else if (name == "--dx" || name == "--cfl" || name == "--cycles" || name == "--checkpoint-every" ||
               name == "--tol") {
      const std::string key = name == "--checkpoint-every" ? "checkpoint_every"
                              : name == "--tol"            ? "tolerance"
                                                           : name.substr(2);
      const double given = name == "--dx"       ? *opt.dx
                           : name == "--cfl"    ? *opt.cfl
                           : name == "--cycles" ? double(*opt.cycles)
                           : name == "--tol"    ? *opt.tolerance
                                                : double(opt.checkpointEvery);
      const double was = resumedNumber(info, key.c_str(), -1e300, 1e300);
      if (given != was) return differs(name, fmt::format("{:g}", given), fmt::format("{:g}", was));
    } else if (name == "--time-stepping") {
      if (opt.timeStepping != resumedText(info, "time_stepping"))
        return differs(name, opt.timeStepping, resumedText(info, "time_stepping"));
    } else {
      return fmt::format(
          "{} cannot be combined with --resume (a resumed run continues the checkpoint's periodic "
          "monolithic run with its own options)",
          name);
    }
  }
  return "";
}

/// What the computation depends on besides the model file: hashed into the checkpoint, and
/// compared key by key on --resume.
json computationOptions(const model::Model& m, const char* stepping, int maxCycles) {
  return {{"dx", m.numerics.dx},
          {"cfl", m.numerics.cfl},
          {"time_stepping", stepping},
          {"coupling_dt_s", m.numerics.couplingDt},
          {"time_step_s", m.numerics.timeStep ? json(*m.numerics.timeStep) : json()},
          {"tolerance", m.run.tolerance},
          {"cycles", maxCycles},
          {"period_s", *m.run.period},
          {"output_interval_s", m.run.outputInterval}};
}

/// --initial-state PATH (a checkpoint.bin or the folder holding it): that run's state at its
/// checkpoint, and `info` a record of where it came from. Throws io::OutputError if unreadable.
coupling::Simulation::PeriodicState readInitialState(const std::string& path, json& record) {
  std::error_code ec;
  const bool isDir = fs::is_directory(path, ec);
  if (!isDir && fs::path(path).filename() != "checkpoint.bin")
    throw io::OutputError(fmt::format("{}: not a checkpoint.bin, nor a folder holding one", path));
  const std::string folder = isDir ? path : fs::path(path).parent_path().string();
  const io::OutputDir d = io::OutputDir::open(folder.empty() ? "." : folder, false);
  json info;
  auto st = io::readCheckpoint(d, info);
  record = {{"file", fs::absolute(d.pathOf("checkpoint.bin")).lexically_normal().string()},
            {"checkpoint_hash", hex(io::hashBytes(d.read("checkpoint.bin")))},
            {"model_file", info.value("model_file", "")},
            {"model_hash", info.value("model_hash", "")},
            {"cycles_done", st.cyclesDone},
            {"time_s", st.time}};
  return st;
}

}  // namespace

int runCommand(const RunOptions& optIn, const RunHooks& hooks) {
  RunOptions opt = optIn;
  const std::atomic<bool>& stop = hooks.stop ? *hooks.stop : installStopSignals();
  // Every refusal and failure is printed as "error: ..." and kept for the caller (the Python
  // module raises it).
  auto fail = [&](const std::string& message) {
    std::cerr << "error: " << message << "\n";
    if (hooks.error) *hooks.error = message;
  };
  // The folder first: locked, and a new run's only (--resume: the checkpoint's own).
  std::optional<RunFolder> folder;
  std::optional<coupling::Simulation::PeriodicState> resumeState;
  json info;
  try {
    folder.emplace(opt.resume.empty() ? opt.out : opt.resume, opt.overwrite, !opt.resume.empty());
    if (!opt.resume.empty()) resumeState = io::readCheckpoint(folder->dir(), info);
  } catch (const io::OutputError& e) {
    fail(e.what());
    return 4;
  }
  if (!folder->note().empty() && !opt.quiet) std::cerr << "note: " << folder->note() << "\n";
  if (resumeState) {
    try {
      if (const auto refusal = checkResumeOptions(opt, info); !refusal.empty()) {
        fail("--resume " + opt.resume + ": " + refusal);
        return 2;
      }
      opt.out = opt.resume;
      opt.model = resumedText(info, "model_file");
      opt.dx = resumedNumber(info, "dx", 1e-300, 1e300);
      opt.cfl = resumedNumber(info, "cfl", 1e-6, 1.0);
      opt.timeStepping = resumedText(info, "time_stepping");
      if (opt.timeStepping != "global" && opt.timeStepping != "local")
        throw io::OutputError(
            fmt::format("checkpoint: 'time_stepping' = \"{}\" is neither global nor local", opt.timeStepping));
      opt.tolerance = resumedNumber(info, "tolerance", 0, 1e300);
      opt.cycles = static_cast<int>(resumedNumber(info, "cycles", resumeState->cyclesDone, 1e9));
      opt.checkpointEvery = static_cast<int>(resumedNumber(info, "checkpoint_every", 0, 1e9));
      // The run's overrides (--set, --scale, its scenarios' operations), as they were applied.
      opt.scenarios.clear(), opt.overrides.clear();
      try {
        for (const auto& o : info.value("overrides", json::array()))
          opt.overrides.push_back(model::operationFromJson(o));
      } catch (const json::exception& e) {
        throw io::OutputError(fmt::format("checkpoint: 'overrides' is unreadable: {}", e.what()));
      }
      if (info.value("completed", false) == true) {
        std::cerr << fmt::format(
            "hemoloop: the run in {} completed after {:g} cycles; nothing to resume (its results "
            "are there)\n",
            opt.resume, resumedNumber(info, "cycles_completed", 1, 1e9));
        return 0;
      }
    } catch (const io::OutputError& e) {
      fail(folder->dir().pathOf("checkpoint.bin") + ": " + e.what());
      return 4;
    }
    if (!opt.quiet)
      std::cerr << fmt::format("hemoloop: resuming {} from its checkpoint after cycle {}\n", opt.resume,
                               resumeState->cyclesDone);
  }
  const std::string file = opt.model.empty() ? defaultModelPath() : opt.model;
  const std::string modelHash = hex(io::hashBytes(fileBytes(file)));
  if (resumeState && modelHash != info.value("model_hash", std::string())) {
    fail(
        fmt::format("--resume {}: the model file {} changed since the checkpoint was written (hash {} "
                    "then, {} now); rerun from the start",
                    opt.resume, file, info.value("model_hash", std::string("missing")), modelHash));
    return 4;
  }
  model::Model m;
  const char* stepping = "global";
  std::vector<model::Scenario> scenarios;
  std::vector<model::OverrideOp> overrideOps;
  std::vector<model::AppliedOverride> applied;
  try {
    overrideOps = model::scenarioOperations(opt.scenarios, opt.overrides, &scenarios);
    scenarios.insert(scenarios.end(), opt.scenariosInOverrides.begin(), opt.scenariosInOverrides.end());
    m = model::loadModelWithOverrides(file, overrideOps, &applied);
  } catch (const model::ModelError& e) {
    fail(e.what());
    return 1;
  }
  try {
    // The file is valid; what is refused now comes from the command line's values (exit 2).
    model::RunOverrides over{opt.dx, opt.cfl, opt.duration, opt.tolerance, opt.cycles, std::nullopt};
    if (!opt.timeStepping.empty())
      over.timeStepping =
          opt.timeStepping == "local" ? model::Numerics::TimeStepping::Local : model::Numerics::TimeStepping::Global;
    model::applyRunOverrides(m, over);
  } catch (const model::ModelError& e) {
    fail(e.what());
    return 2;
  }
  if (m.numerics.timeStepping == model::Numerics::TimeStepping::Local) stepping = "local";
  try {
    if (opt.strict) model::throwIfWarnings(m);
  } catch (const model::ModelError& e) {
    fail(e.what());
    return 1;
  }
  if (!m.warnings.empty()) std::cerr << model::formatWarnings(m) << "\n";
  const int threads =
      opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));

  std::optional<coupling::Simulation> sim;
  try {
    sim.emplace(m);
    if (resumeState) sim->restore(*resumeState);
  } catch (const std::invalid_argument& e) {
    fail(e.what());
    return 1;
  }
  // Warm start: another run's periodic state instead of the model's initial state.
  json initialState;
  if (!opt.initialState.empty()) {
    if (opt.coupling != "monolithic" || opt.duration || !m.run.period) {
      std::cerr << "error: --initial-state needs a periodic monolithic run (run.period_s, no --duration, no --coupling "
                   "iteration)\n";
      return 2;
    }
    try {
      const auto st = readInitialState(opt.initialState, initialState);
      initialState["volume_shift_Pa"] = sim->warmStart(st);
    } catch (const io::OutputError& e) {
      std::cerr << "error: --initial-state: " << e.what() << "\n";
      return 4;
    } catch (const std::invalid_argument& e) {
      std::cerr << fmt::format(
          "error: --initial-state {}: the state does not fit the model {}: {}; a warm start "
          "needs the same vessels, junctions, beds and heart and the same grid\n",
          opt.initialState, file, e.what());
      return 2;
    }
    if (!opt.quiet)
      std::cerr << fmt::format(
          "hemoloop: starting from the state of {} after cycle {} (bed pressures shifted by {:+.4g} "
          "Pa to this model's blood volume)\n",
          initialState["file"].get<std::string>(), initialState["cycles_done"].get<int>(),
          initialState["volume_shift_Pa"].get<double>());
  }
  if (!opt.quiet) {
    // What the run will cost, before it starts: ~10 ns per node update and core, all in (measured
    // on the built-in body, README "Performance"); a rough guide, not a promise.
    constexpr double kSecondsPerNodeUpdate = 1e-8;
    const double rate = nodeUpdatesPerSecond(sim->network(), m);
    const double simulated = m.run.period && !opt.duration ? *m.run.period : m.run.duration;
    std::cerr << fmt::format(
        "  grid: {} nodes (dx <= {:g} mm), {} time stepping: about {:.3g} M node updates per "
        "simulated second, roughly {:.2g} s of computing per {} on {} thread{}\n",
        sim->network().gridNodes(), m.numerics.dx * 1e3, stepping, rate / 1e6,
        rate * simulated * kSecondsPerNodeUpdate / threads, m.run.period && !opt.duration ? "cycle" : "run", threads,
        threads == 1 ? "" : "s");
  }

  // The long-time phase: --transport-duration, else the model's run.transport_duration_s.
  // The long-time phase: the flag, else a glucose–insulin model's basal phase and test, else the
  // model file's run.transport_duration_s.
  const double transportDuration = opt.transportDuration ? *opt.transportDuration
                                   : m.metabolism        ? MetabolismRun::duration(m)
                                                         : m.run.transportDuration;
  const char* durationFrom = opt.transportDuration ? "--transport-duration"
                             : m.metabolism        ? "metabolism/0/basal_phase_min + duration_min"
                                                   : "run.transport_duration_s";
  if ((transportDuration > 0 || opt.transportDx > 0) && m.solutes.empty()) {
    std::cerr << fmt::format(
        "error: {} need a model with solutes (docs/model-format.md, \"Solutes\"; a scenario's "
        "\"add\": {{\"solutes\": [...]}})\n",
        opt.transportDx > 0 ? "--transport-dx and --transport-duration" : durationFrom);
    return 2;
  }
  if (transportDuration > 0 && (!m.run.period || opt.duration)) {
    std::cerr << fmt::format("error: {} = {:g} s needs a periodic run (run.period_s, no --duration)\n", durationFrom,
                             transportDuration);
    return 2;
  }
  // With a long-time phase the transport's cells are at least the requested grid spacing: the
  // finer cells min_cells gives short vessels would set the replay's sub-steps (docs/transport.md).
  // The transport's cells: the flag, else a glucose–insulin model's own, else the flow grid's dx
  // for a long-time phase.
  const double transportDx = opt.transportDx > 0     ? opt.transportDx
                             : m.metabolism          ? m.metabolism->transportDx
                             : transportDuration > 0 ? m.numerics.dx
                                                     : 0.0;
  if (!m.solutes.empty() && (opt.coupling == "iteration" || !opt.resume.empty() || !opt.initialState.empty())) {
    std::cerr << fmt::format(
        "error: the model declares solutes, which are carried by the monolithic marcher from "
        "the model's own start: {} is not available with solutes yet\n",
        opt.coupling == "iteration" ? "--coupling iteration"
        : !opt.resume.empty()       ? "--resume"
                                    : "--initial-state");
    return 2;
  }
  std::optional<coupling::CycleIteration> iteration;
  if (opt.coupling == "iteration") {
    if (!m.run.period || opt.duration || !opt.resume.empty()) {
      fail("--coupling iteration needs a periodic run (run.period_s, no --duration, no --resume)");
      return 1;
    }
    try {
      coupling::IterationOptions io{opt.scheduler,  threads,      opt.split,
                                    opt.relaxation, opt.exchange, opt.volumeCorrection};
      io.acceleration = {opt.acceleration, opt.initialRelaxation, opt.reusedIterations, opt.filter, opt.filterLimit};
      io.residualTolerance = opt.residualTolerance;
      io.ordering = opt.ordering;
      iteration.emplace(m, io);
    } catch (const std::invalid_argument& e) {
      fail(e.what());
      return 1;
    }
  }
  // The two-level start (--coarse-start DX): a cheap monolithic run of the same model on the
  // coarse grid to its periodic state (J < kCoarseTol), interpolated onto this grid as the
  // iteration's start and k = 0 series. Its cost is part of the run's: reported and in summary.json.
  json coarseStartInfo;
  if (opt.coarseStart > 0 && !iteration) {
    fail("--coarse-start needs --coupling iteration");
    return 2;
  }
  if (iteration && opt.coarseStart > 0) {
    constexpr int kCoarseCycles = 60;
    constexpr double kCoarseTol = 1e-3;
    model::Model mc = m;
    mc.numerics.dx = opt.coarseStart;
    mc.run.outputInterval = mc.numerics.couplingDt;  // the warm start needs every coupling sample
    try {
      coupling::Simulation coarse(mc);
      const auto rc = coarse.runPeriodic(*mc.run.period, kCoarseCycles, kCoarseTol);
      if (rc.end != coupling::Simulation::PeriodicReport::End::Completed) {
        fail(fmt::format("--coarse-start {:g}: the coarse monolithic run failed: {}", opt.coarseStart, rc.error));
        return rc.end == coupling::Simulation::PeriodicReport::End::Interrupted ? 130 : 3;
      }
      iteration->startFrom(coarse.network(), rc.last);
      coarseStartInfo = {{"dx", opt.coarseStart},     {"grid_nodes", coarse.network().gridNodes()},
                         {"cycles", rc.cycles},       {"J", rc.J.empty() ? json() : json(rc.J.back())},
                         {"converged", rc.converged}, {"wall_seconds", rc.run.wallSeconds}};
      if (!opt.quiet)
        std::cerr << fmt::format(
            "  two-level start: monolithic run at dx <= {:g} mm ({} nodes), {} cycles{} in {:.2f} s; its state "
            "interpolated onto this grid\n",
            opt.coarseStart * 1e3, coarse.network().gridNodes(), rc.cycles,
            rc.converged ? fmt::format(" to J < {:g}", kCoarseTol) : std::string(" (J not below 1e-3)"),
            rc.run.wallSeconds);
    } catch (const std::invalid_argument& e) {
      fail(fmt::format("--coarse-start {:g}: {}", opt.coarseStart, e.what()));
      return 1;
    }
  }
  const bool periodic = m.run.period.has_value() && !opt.duration;  // --duration: a fixed-length run
  // The iteration passes information one subsystem per iteration, so it needs many more
  // iterations than the time march needs cycles (whole body: ~80 to J < 0.05): without
  // --cycles it may take up to kIterationLimit.
  constexpr int kIterationLimit = 300;
  const int maxCycles =
      iteration && !opt.cycles ? std::max(m.run.cycles.value_or(30), kIterationLimit) : m.run.cycles.value_or(30);
  // What a resumed run needs to be the same run; the state itself goes to checkpoint.bin.
  json computation = periodic ? computationOptions(m, stepping, maxCycles) : json();
  json overridesGiven = json::array();
  for (const auto& op : overrideOps) overridesGiven.push_back(model::operationJson(op));
  if (periodic && !overrideOps.empty())
    computation["overrides"] = overridesGiven;  // a changed model is another computation
  json checkpointInfo = {{"model_file", fs::absolute(file).string()},
                         {"model_hash", modelHash},
                         {"dx", m.numerics.dx},
                         {"cfl", m.numerics.cfl},
                         {"time_stepping", stepping},
                         {"tolerance", m.run.tolerance},
                         {"cycles", maxCycles},
                         {"checkpoint_every", opt.checkpointEvery},
                         {"computation", computation},
                         {"computation_hash", hex(io::hashBytes(computation.dump()))}};
  if (!overrideOps.empty()) checkpointInfo["overrides"] = overridesGiven;
  // A warm-started run's start, kept through --resume (the resumed state is its own checkpoint's).
  if (!initialState.is_null()) checkpointInfo["initial_state"] = initialState;
  if (resumeState && info.contains("initial_state")) checkpointInfo["initial_state"] = info["initial_state"];
  if (resumeState && info.value("computation", json()) != computation) {
    std::string keys;
    const json was = info.value("computation", json::object());
    for (const auto& [k, v] : computation.items())
      if (!was.is_object() || was.value(k, json()) != v)
        keys += fmt::format("{}{} ({} then, {} now)", keys.empty() ? "" : ", ", k,
                            was.is_object() ? was.value(k, json()).dump() : "?", v.dump());
    fail(fmt::format("--resume {}: the computation's options differ from the checkpoint's: {}", opt.resume, keys));
    return 4;
  }
  const io::OutputDir& dir = folder->dir();
  std::vector<std::string> names;
  for (const auto& p : m.probes) names.push_back(p.name);
  json summary = {
      {"model", m.name}, {"model_file", fs::absolute(file).string()}, {"coupling", "monolithic"}, {"threads", threads}};
  // Every value the overrides changed, and the scenarios they came from (README: "Changing the body").
  summary["overrides"] = model::overridesJson(applied);
  if (checkpointInfo.contains("initial_state")) summary["initial_state"] = checkpointInfo["initial_state"];
  summary["scenarios"] = json::array();
  for (const auto& sc : scenarios)
    summary["scenarios"].push_back(
        {{"file", fs::absolute(sc.file).string()}, {"description", sc.description}, {"source", sc.source}});
  using End = coupling::Simulation::PeriodicReport::End;
  End end = End::Completed;
  std::string failure;
  std::optional<coupling::Simulation::PeriodicState> lastBoundary = resumeState;
  bool checkpointWritten = resumeState.has_value();
  json runWarnings = json::array();  // implausible results, found after the run (analysis/PlausibleState.hpp)
  try {
    folder->setStatus("running", {{"command", "run"}, {"model_file", fs::absolute(file).string()}});
    io::ProbeCsvWriter csv(dir, "probes.csv", names);
    StatsSink stats(csv, names.size(), csvEvery(m));
    std::unique_ptr<TransportRun> transport;
    if (!m.solutes.empty()) {
      try {
        transport = std::make_unique<TransportRun>(m, *sim, dir, transportDx);
      } catch (const std::invalid_argument& e) {
        fail(fmt::format("{}: {}", file, e.what()));
        folder->setStatus("failed", {{"command", "run"}, {"error", e.what()}});
        return 1;
      }
    }
    if (!opt.quiet)
      std::cerr << fmt::format("hemoloop: {} ({} vessels), {:g} s simulated, output in {}/\n", m.name, m.vessels.size(),
                               m.run.duration, opt.out);
    coupling::RunReport rep;
    if (periodic) {
      if (!opt.quiet)
        std::cerr << fmt::format("  periodic run: period {:g} s, at most {} {}, stop at J < {:g}\n", *m.run.period,
                                 maxCycles, iteration ? "iterations" : "cycles", m.run.tolerance);
      if (!opt.quiet && iteration && opt.residualTolerance > 0)
        std::cerr << fmt::format("  (the iteration stops at a relative residual < {:g} instead; J is reported)\n",
                                 opt.residualTolerance);
      double wallSoFar = 0;
      coupling::Simulation::PeriodicReport pr;
      auto onCycle = [&](const coupling::Simulation::CycleInfo& c) {
        wallSoFar += c.wallSeconds;
        if (opt.quiet) return;
        const double left = (maxCycles - c.cycle) * wallSoFar / c.cycle;
        // The iteration does not conserve volume by itself: show its drift and the correction.
        const std::string vol =
            iteration ? fmt::format("  residual {:.3e}  V = {:.2f} ml (dP = {:+.3g} Pa)",
                                    iteration->timings().back().residual, iteration->timings().back().volume * 1e6,
                                    iteration->timings().back().volumeShift)
                      : std::string();
        std::cerr << fmt::format("  cycle {:3d}  J = {:<10}  {:.2f} s  (at most {:.0f} s left){}\n", c.cycle,
                                 std::isnan(c.J) ? std::string("-") : fmt::format("{:.3e}", c.J), c.wallSeconds, left,
                                 vol);
      };
      if (iteration) {
        // --coupling iteration (eq. 25): the same report, so everything below is shared.
        pr = iteration->runPeriodic(maxCycles, m.run.tolerance, onCycle, &stop);
        summary["coupling"] = "iteration";
        summary["parallel"] = iterationTimingsJson(*iteration);
        if (!coarseStartInfo.is_null()) summary["coarse_start"] = coarseStartInfo;
      } else
        pr = sim->runPeriodic(
            *m.run.period, maxCycles, m.run.tolerance, onCycle, resumeState ? &*resumeState : nullptr,
            [&](coupling::Simulation::PeriodicState& st) {
              if (opt.checkpointEvery > 0 && st.cyclesDone % opt.checkpointEvery == 0) {
                io::writeCheckpoint(dir, st, checkpointInfo);
                checkpointWritten = true;
              }
              // Kept without its convergence signals, which are those of the last complete
              // cycle (pr.last): a second copy of a cycle would only sit in memory.
              st.previous = {};
              lastBoundary = std::move(st);
            },
            &stop);
      end = pr.end, failure = pr.error;
      if (end == End::Interrupted && lastBoundary) {
        if (lastBoundary->previous.P.empty()) {
          // The boundary after cycle k, stopped within cycle k + 1: its signals are cycle k's.
          if (pr.cycles != lastBoundary->cyclesDone || !pr.last.samples())
            throw std::logic_error("run: the last boundary is not that of the last complete cycle");
          lastBoundary->previous = pr.last.convergenceSignals();
        }
        io::writeCheckpoint(dir, *lastBoundary, checkpointInfo);
        checkpointWritten = true;
      }
      rep = pr.run;
      if (transport && transportDuration > 0 && end == End::Completed) {
        if (!opt.quiet)
          std::cerr << fmt::format("  long-time transport: {:g} s on the last cycle's flow{}\n", transportDuration,
                                   m.metabolism ? " with the glucose-insulin model" : "");
        try {
          transport->replay(transportDuration, [&](double t, double T) {
            if (!opt.quiet) std::cerr << fmt::format("\r  transport t = {:.1f} / {:.1f} s", t, T) << std::flush;
          });
          if (!opt.quiet) std::cerr << "\n";
        } catch (const std::exception& e) {
          end = End::Failed, failure = std::string("long-time transport: ") + e.what();
        }
      }
      for (std::size_t k = 0; k < pr.lastTimes.size(); ++k) stats.sample(pr.lastTimes[k], pr.lastProbesAt(k));
      summary.update(periodicSummary(m, pr));
      if (pr.last.samples())
        for (const auto& f : cycleFindings(m, pr.last)) {
          runWarnings.push_back({{"vessel", f.vessel}, {"site", f.site}, {"t_s", f.t}, {"message", f.message}});
          if (!opt.quiet) std::cerr << "  warning: last cycle: " << f.message << "\n";
        }
      summary["tolerance"] = m.run.tolerance;
      summary["period_s"] = *m.run.period;
      summary["probes_csv_holds"] =
          pr.last.samples() ? "last complete cycle, t_s from its start" : "nothing (no complete cycle)";
      summary["results_h5"] = pr.last.samples() > 0;
      if (pr.last.samples()) {
        io::ResultsMeta meta;
        meta.model = m.name;
        for (const auto& v : m.vessels) meta.vesselIds.push_back(v.id), meta.vesselNames.push_back(v.name);
        for (const auto& b : m.beds) meta.bedIds.push_back(b.id);
        if (m.heart)
          for (const auto& c : m.heart->compartments) meta.pulmonaryIds.push_back(c.id);
        meta.J = pr.J;
        io::writeResultsHdf5(dir, "results.h5", pr.last, meta, transport ? &transport->results() : nullptr);
        if (!m.beds.empty()) io::writeBedsCsv(dir, "beds.csv", pr.last, meta.bedIds, csvEvery(m));
        if (pr.last.hasHeart) io::writeHeartCsv(dir, "heart.csv", pr.last, meta.pulmonaryIds, csvEvery(m));
      }
    } else {
      try {
        rep = sim->run(
            m.run.duration, &stats,
            [&](double t, double T) {
              if (!opt.quiet) std::cerr << fmt::format("\r  t = {:.4f} / {:.4f} s", t, T) << std::flush;
            },
            &stop);
      } catch (const coupling::SimulationError& e) {
        end = End::Failed, failure = e.what();
      } catch (const coupling::Interrupted& e) {
        end = End::Interrupted, failure = e.what();
      }
      if (!opt.quiet) std::cerr << "\n";
      summary["probes_csv_holds"] = end == End::Completed ? "whole run" : "the run up to where it ended";
    }
    csv.close();
    summary["csv_interval_s"] = m.run.outputInterval * double(csvEvery(m));  // probes.csv, beds.csv, heart.csv
    if (transport) {
      transport->close();
      summary["transport"] = transport->summary(sim->network());
      if (summary["transport"].contains("metabolism")) {  // its own section (docs/metabolism.md)
        summary["metabolism"] = summary["transport"]["metabolism"];
        summary["transport"].erase("metabolism");
      }
    }
    const char* status = end == End::Completed ? "completed" : end == End::Failed ? "failed" : "interrupted";
    summary["status"] = status;
    if (end != End::Completed) summary["error"] = failure;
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
    {
      // The 0D equations see only the stressed volume; the unstressed volumes V0 add to it.
      double V0 = 0;
      for (const auto& b : m.beds)
        for (const auto& c : b.c) V0 += c.V0;
      if (m.heart)
        for (const auto& c : m.heart->compartments) V0 += c.V0;
      summary["blood_volume_ml"]["unstressed"] = V0 * 1e6;
      summary["blood_volume_ml"]["total_end"] = (rep.volumeEnd + V0) * 1e6;
    }
    json probes = json::object();
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto& s = stats.stats[i];
      if (s.n == 0) continue;
      probes[names[i]] = {{"vessel", m.vessels[m.probes[i].vessel].id},
                          {"x_m", m.probes[i].x},
                          {"P_min_Pa", s.minP},
                          {"P_max_Pa", s.maxP},
                          {"P_mean_Pa", s.sumP / s.n},
                          {"Q_min_m3_s", s.minQ},
                          {"Q_max_m3_s", s.maxQ},
                          {"Q_mean_m3_s", s.sumQ / s.n}};
    }
    summary["probes"] = probes;
    if (!periodic) {
      // Fixed-length runs keep no cycle record: the probes' pressure extremes are judged.
      const analysis::StateLimits lim;
      for (std::size_t i = 0; i < names.size(); ++i) {
        const auto& st = stats.stats[i];
        if (st.n == 0 || (st.minP >= lim.pMinPa && st.maxP <= lim.pMaxPa)) continue;
        const std::string msg = fmt::format("probe '{}': P from {:.0f} to {:.0f} mmHg, outside {:g} to {:g} mmHg",
                                            names[i], st.minP / physics::kPaPerMmHg, st.maxP / physics::kPaPerMmHg,
                                            lim.pMinPa / physics::kPaPerMmHg, lim.pMaxPa / physics::kPaPerMmHg);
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
    io::writeJsonAtomically(dir, "summary.json", summary);
    const bool reportOk = writeRunReport(dir, opt.quiet);  // DIR/report.html of what there is
    json extra = {{"command", "run"}, {"model_file", fs::absolute(file).string()}};
    if (end != End::Completed) extra["error"] = failure;
    folder->setStatus(status, extra);
    if (end == End::Completed && checkpointWritten && lastBoundary) {
      // Marked, so that a --resume of a finished run only says so.
      json done = checkpointInfo;
      done["completed"] = true;
      done["cycles_completed"] = summary.value("cycles", 0);
      // The state alone: nothing resumes a completed run, and --initial-state reads the vessels
      // and the 0D states, not the convergence signals of the cycle before (13 of the 13.2 MB
      // for the built-in body).
      lastBoundary->previous = {};
      io::writeCheckpoint(dir, *lastBoundary, done);
    }
    if (end == End::Failed) {
      std::cerr << "\n";
      fail(failure);
      std::cerr << "(results up to the last complete cycle are in " << opt.out << "/)\n";
      if (!m.warnings.empty())
        std::cerr << fmt::format(
            "note: the model has {} plausibility warning{} (printed before the run): a value in the "
            "wrong unit is a likely cause\n",
            m.warnings.size(), m.warnings.size() == 1 ? "" : "s");
      return 3;
    }
    if (end == End::Interrupted) {
      if (hooks.error) *hooks.error = failure;
      std::cerr << fmt::format(
          "\nhemoloop: {}; results so far written, {}/status.json says interrupted; {}\n", failure, opt.out,
          lastBoundary ? fmt::format("checkpoint after cycle {} written. Continue with: hemoloop run "
                                     "--resume {}",
                                     lastBoundary->cyclesDone, opt.out)
                       : std::string("no checkpoint to resume from"));
      return kInterruptedExit;
    }
    if (!reportOk) {  // a failure is printed, the results stay
      if (hooks.error)
        *hooks.error =
            "the report could not be written (" + dir.pathOf("report.html") + "); the other results are there";
      return 4;
    }
  } catch (const io::OutputError& e) {
    fail(e.what());
    try {
      folder->setStatus("failed", {{"command", "run"}, {"error", e.what()}});
    } catch (const io::OutputError&) {  // the disk that failed may refuse this too: the message above stands
    }
    return 4;
  }
  if (!opt.quiet) std::cerr << fmt::format("done: {}/probes.csv, {}/summary.json\n", opt.out, opt.out);
  return 0;
}

}  // namespace hemoloop::cli
