#include "cli/ScalingCommand.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <fmt/format.h>
#include <iostream>
#include <thread>

#include "cli/RunCommand.hpp"
#include "cli/RunFolder.hpp"
#include "cli/StopSignal.hpp"
#include "cli/TimeToPeriodic.hpp"
#include "io/CostProfileFile.hpp"
#include "io/JsonFile.hpp"
#include "io/ProbeCsvWriter.hpp"  // OutputError
#include "model/ModelLoader.hpp"
#include "parallel/Metrics.hpp"
#include "parallel/ScheduleSimulator.hpp"
#include "parallel/Scheduler.hpp"

namespace hemoloop::cli {

namespace fs = std::filesystem;
using nlohmann::json;

json iterationTimingsJson(const coupling::CycleIteration& it) {
  json j = {{"scheduler", it.options().scheduler},
            {"threads", it.options().threads},
            {"split", it.options().split},
            {"tasks", it.tasks().size()},
            {"exchange", it.options().exchange},
            {"volume_correction", it.options().volumeCorrection},
            {"target_volume_ml", it.targetVolume() * 1e6},
            {"acceleration", it.options().acceleration.method},
            {"residual_tolerance", it.options().residualTolerance},
            {"ordering", it.options().ordering}};
  json rows = json::array();
  for (const auto& t : it.timings())
    rows.push_back(
        {{"iteration", t.iteration},
         {"makespan_s", t.makespan},
         {"task_seconds", t.taskSeconds},
         {"S", t.speedup},
         {"E", t.efficiency},
         {"C_Loss", t.cLoss},
         {"C_Var", t.cVar},
         {"busy_s", t.report.busySeconds},
         {"volume_ml", t.volume * 1e6},
         {"volume_shift_Pa", t.volumeShift},
         {"residual", t.residual},
         {"columns", t.columns},
         {"kind_seconds",
          {{"F", t.kindSeconds[0]}, {"C", t.kindSeconds[1]}, {"H", t.kindSeconds[2]}, {"R", t.kindSeconds[3]}}}});
  j["iterations"] = rows;
  return j;
}

namespace {

/// One point of a scaling curve: measured, or predicted by the schedule simulator.
struct CurvePoint {
  int p = 1;
  bool measured = false;
  double makespan = 0, S = 1, E = 1, cLoss = 0, cVar = 0;
};

CurvePoint predicted(const parallel::Prediction& q) {
  return {q.workers, false, q.makespanSeconds, q.speedup, q.efficiency, q.cLoss, q.cVar};
}

constexpr const char* kCsvHeader = "scheduler,p,measured,makespan_s,S,E,C_Loss,C_Var\n";

/// A scheduler's curve: its rows of scaling.csv (appended to `csv`), and its object of
/// scaling.json's "schedulers".
json writeCurve(std::string& csv, const std::string& name, const std::vector<CurvePoint>& pts) {
  json s = {{"p", json::array()},         {"S", json::array()},     {"E", json::array()},
            {"C_Loss", json::array()},    {"C_Var", json::array()}, {"measured", json::array()},
            {"makespan_s", json::array()}};
  for (const auto& q : pts) {
    s["p"].push_back(q.p), s["S"].push_back(q.S), s["E"].push_back(q.E), s["C_Loss"].push_back(q.cLoss);
    s["C_Var"].push_back(q.cVar), s["measured"].push_back(q.measured), s["makespan_s"].push_back(q.makespan);
    csv += fmt::format("{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", name, q.p, q.measured ? 1 : 0, q.makespan, q.S,
                       q.E, q.cLoss, q.cVar);
  }
  return s;
}

/// DIR locked for this command (one run per folder, --overwrite), its status "running"; or the
/// error printed (exit code 4).
bool openFolder(const ScalingOptions& opt, const json& what, std::optional<RunFolder>& folder) {
  try {
    folder.emplace(opt.out, opt.overwrite, false);
    json extra = what;
    extra["command"] = "scaling";
    folder->setStatus("running", extra);
    return true;
  } catch (const io::OutputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return false;
  }
}

/// scaling.csv and scaling.json written atomically through the folder, then its status; false
/// (error printed, exit code 4) if a write failed.
bool writeScalingFiles(RunFolder& folder, const std::string& csv, json out, const std::string& status,
                       const json& what) {
  out["status"] = status;
  try {
    folder.dir().write("scaling.csv", csv);
    io::writeJsonAtomically(folder.dir(), "scaling.json", out);
    json extra = what;
    extra["command"] = "scaling";
    folder.setStatus(status, extra);
    return true;
  } catch (const io::OutputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return false;
  }
}

/// Every name a known scheduler, or the error printed (exit code 1).
bool knownSchedulers(const std::vector<std::string>& names) {
  for (const auto& n : names) {
    try {
      (void)parallel::makeScheduler(n);
    } catch (const std::invalid_argument& e) {
      std::cerr << "error: " << e.what() << "\n";
      return false;
    }
  }
  return true;
}

// The paper's algorithms M1 … M16 (sjf on R tasks cut into k parts), then lpt and steal.
constexpr int kPaperSplits[] = {1, 2, 4, 8, 16};
constexpr int kPaperCores = 24;  // the paper's machine: every replay covers p = 1 … 24

int replayCommand(const ScalingOptions& opt) {
  io::CostProfileFile file;
  try {
    file = io::readCostProfile(opt.costs);
  } catch (const io::CostFileError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  auto& profile = file.profile;
  if (opt.overhead) {
    if (!std::isfinite(*opt.overhead) || *opt.overhead < 0) {
      std::cerr << fmt::format("error: --overhead {}: accepted a number of seconds per task, finite and >= 0\n",
                               *opt.overhead);
      return 1;
    }
    profile.overheadSeconds = *opt.overhead;
  }
  const std::vector<std::string> names = opt.schedulers.empty() ? parallel::schedulerNames() : opt.schedulers;
  if (!knownSchedulers(names)) return 1;
  const int pMax = std::max(opt.pMax, kPaperCores);
  const double serial = parallel::serialSeconds(profile);

  struct Curve {
    std::string name, scheduler;
    int split;
  };
  std::vector<Curve> curves;
  for (const auto& n : names) {
    if (n == "sjf")
      for (int k : kPaperSplits)
        curves.push_back({fmt::format("M{}", k), n, k});  // fmt, not "M" + string: GCC 12 -Wrestrict
    else
      curves.push_back({n, n, opt.split});
  }

  std::optional<RunFolder> folder;
  if (!openFolder(opt, {{"costs_file", fs::absolute(opt.costs).string()}}, folder)) return 4;
  std::string csv = kCsvHeader;
  json tasks = json::array();
  for (const auto& k : profile.kinds)
    tasks.push_back({{"kind", std::string(parallel::toString(k.kind))}, {"count", k.count}, {"cost_s", k.seconds}});
  json out = {{"costs_file", fs::absolute(opt.costs).lexically_normal().string()},
              {"p_max", pMax},
              {"split", opt.split},
              {"replay",
               {{"source", file.source},
                {"tasks", tasks},
                {"overhead_s", profile.overheadSeconds},
                {"split_repeated_fraction", profile.splitRepeatedFraction},
                {"serial_s", serial}}}};
  json scheds = json::object(), order = json::array();
  if (!opt.quiet)
    std::cout << fmt::format(
        "replay of {}: T(1) = {:.6g} s per iteration (30 iterations: {:.1f} h), overhead {:g} s per task\n", opt.costs,
        serial, 30 * serial / 3600, profile.overheadSeconds);
  for (const auto& c : curves) {
    const auto sim = parallel::ScheduleSimulator::fromProfile(profile, c.split);
    std::vector<CurvePoint> pts;
    for (const auto& q : sim.sweep(*parallel::makeScheduler(c.scheduler), pMax)) pts.push_back(predicted(q));
    json s = writeCurve(csv, c.name, pts);
    s["scheduler"] = c.scheduler, s["split"] = c.split;
    scheds[c.name] = s;
    order.push_back(c.name);
    if (!opt.quiet) {
      const auto& q = pts[kPaperCores - 1];
      std::cout << fmt::format(
          "  {:<5} p = {}: T = {:.6g} s (30 iterations: {:.2f} h), S = {:.2f}, E = {:.3f}, C_Loss = {:.2f} %, "
          "C_Var = {:.2f} %\n",
          c.name, kPaperCores, q.makespan, 30 * q.makespan / 3600, q.S, q.E, q.cLoss, q.cVar);
    }
  }
  out["schedulers"] = scheds;
  out["order"] = order;  // a JSON object has no order; M1 … M16 should not read M1, M16, M2
  if (!writeScalingFiles(*folder, csv, out, "completed", {{"costs_file", fs::absolute(opt.costs).string()}})) return 4;
  if (!opt.quiet) {
    std::cout << std::flush;  // the table first, then the last word on stderr
    std::cerr << fmt::format("done: {}/scaling.csv, {}/scaling.json (a replay)\n", opt.out, opt.out);
  }
  return 0;
}

/// The answer on stdout: the counts, the two curves at p = 1, 2, 4 … p_max, and from which p on the
/// iteration is faster.
void printTimeToPeriodic(const json& t) {
  auto num = [](const json& v) { return v.is_null() ? std::string("-") : fmt::format("{:.4g}", v.get<double>()); };
  const auto& it = t["iteration"];
  std::cout << fmt::format(
      "time to the periodic state (within {:g} %): iteration {} iterations ({}, {}, coarse start {}), monolithic {} "
      "cycles{}\n",
      100 * t["closeness"].get<double>(), it["iterations_to_closeness"].dump(), it["acceleration"].get<std::string>(),
      it["ordering"].get<std::string>(), t.contains("coarse_start") ? num(t["coarse_start"]["dx"]) + " m" : "none",
      t["monolithic"]["cycles_to_closeness"].dump(),
      t.contains("coarse_start")
          ? fmt::format(" ({} from the coarse start)", t["monolithic"]["cycles_to_closeness_from_coarse_start"].dump())
          : std::string());
  const auto& c = t["curves"];
  for (std::size_t i = 0; i < c["p"].size(); ++i) {
    const int p = c["p"][i].get<int>();
    if (p > 2 && (p & (p - 1)) != 0 && i + 1 != c["p"].size()) continue;
    std::cout << fmt::format("  p = {:4d} {}: iteration {} s, monolithic {} s, monolithic from the coarse start {} s\n",
                             p, c["measured"][i].get<bool>() ? "measured " : "simulated", num(c["iteration_s"][i]),
                             num(c["monolithic_s"][i]), num(c["monolithic_coarse_start_s"][i]));
  }
  auto verdict = [&](const char* from, const char* stays, const char* what) {
    const auto& a = t["answer"][from];
    std::cout << (a.is_null() ? fmt::format("  {}: the iteration is not faster at any p <= {}\n", what, c["p"].size())
                              : fmt::format("  {}: the iteration is faster from p = {}{}\n", what, a.get<int>(),
                                            t["answer"][stays].get<bool>() ? " on" : " (not at every p after)"));
  };
  verdict("iteration_beats_monolithic_from_p", "stays_ahead_to_p_max", "the marcher's rest r/p");
  verdict("iteration_beats_monolithic_from_p_rest_serial", "stays_ahead_to_p_max_rest_serial",
          "the marcher's rest serial");
}

}  // namespace

int scalingCommand(const ScalingOptions& opt) {
  if (!opt.costs.empty()) return replayCommand(opt);
  const std::atomic<bool>& stop = installStopSignals();
  const std::string file = opt.model.empty() ? defaultModelPath() : opt.model;
  model::Model m;
  try {
    m = model::loadModelFile(file);
    if (opt.dx) model::applyRunOverrides(m, {opt.dx, std::nullopt, std::nullopt, std::nullopt, std::nullopt, {}});
  } catch (const model::ModelError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  if (!m.run.period) {
    std::cerr << "error: " << file << ": scaling needs a periodic model (run.period_s)\n";
    return 1;
  }
  std::vector<std::string> names = opt.schedulers.empty() ? parallel::schedulerNames() : opt.schedulers;
  if (!knownSchedulers(names)) return 1;
  const int cores = opt.cores > 0 ? opt.cores : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int pMax = std::max(opt.pMax, cores);
  if (opt.timeToPeriodic && cores < 2) {  // refused before anything runs
    std::cerr << fmt::format("error: --time-to-periodic needs --cores 2 or more (it measures p = 1 and 2), got {}\n",
                             cores);
    return 1;
  }
  std::optional<RunFolder> folder;
  if (!openFolder(opt, {{"model_file", fs::absolute(file).string()}}, folder)) return 4;
  // A measurement that cannot go on: the error printed, the folder's status "failed", the exit code.
  const auto failed = [&](const char* what, int code) {
    std::cerr << "error: " << what << "\n";
    try {
      folder->setStatus("failed", {{"command", "scaling"}, {"error", what}});
    } catch (const io::OutputError&) {  // the error above is the one to report
    }
    return code;
  };
  json out = {{"model", m.name},         {"model_file", fs::absolute(file).string()},
              {"split", opt.split},      {"iterations_per_measurement", opt.iterations},
              {"cores_measured", cores}, {"p_max", pMax}};
  json scheds = json::object(), check = json::object();
  std::string csv = kCsvHeader;  // written with scaling.json at the end, atomically
  std::string status = "completed";
  for (const auto& name : names) {
    std::vector<coupling::IterationTiming> measured;
    try {
      for (int p = 1; p <= cores; ++p) {
        coupling::CycleIteration it(m, {name, p, opt.split});
        coupling::IterationTiming last;
        for (int k = 0; k < std::max(1, opt.iterations) && !stop.load(); ++k) last = it.iterate(nullptr);
        if (stop.load()) break;  // an iteration is the safe point: this measurement is incomplete
        measured.push_back(std::move(last));
        if (!opt.quiet)
          std::cerr << fmt::format("  {:<5} p = {:2d}: T = {:.3f} s, C_Loss = {:.1f} %\n", name, p,
                                   measured.back().makespan, measured.back().cLoss);
      }
    } catch (const coupling::SimulationError& e) {
      return failed(e.what(), 3);
    }
    if (stop.load()) {
      status = "interrupted";
      break;
    }
    const auto sched = parallel::makeScheduler(name);
    const auto sim = parallel::ScheduleSimulator::fromReport(measured.front().report);
    const auto pred = sim.sweep(*sched, pMax);
    const double T1 = measured.front().makespan;
    std::vector<CurvePoint> pts;
    for (int p = 1; p <= pMax; ++p) {
      if (p > cores) {
        pts.push_back(predicted(pred[static_cast<std::size_t>(p - 1)]));
        continue;
      }
      const auto& t = measured[static_cast<std::size_t>(p - 1)];
      pts.push_back({p, true, t.makespan, parallel::speedup(T1, t.makespan), parallel::efficiency(T1, t.makespan, p),
                     t.cLoss, t.cVar});
    }
    scheds[name] = writeCurve(csv, name, pts);
    if (cores >= 2) {
      const double pred2 = pred[1].makespanSeconds, meas2 = measured[1].makespan;
      check[name] = {{"predicted_s", pred2}, {"measured_s", meas2}, {"ratio", meas2 > 0 ? pred2 / meas2 : 0.0}};
      if (!opt.quiet)
        std::cout << fmt::format(
            "{}: simulator p=2 makespan {:.4f} s, measured {:.4f} s, ratio predicted/measured = {:.3f}\n", name, pred2,
            meas2, meas2 > 0 ? pred2 / meas2 : 0.0);
    }
  }
  out["schedulers"] = scheds;
  out["p2_check"] = check;
  out["dx"] = m.numerics.dx;
  if (opt.timeToPeriodic && status == "completed") {
    TimeToPeriodicOptions t;
    t.cores = cores, t.pMax = pMax, t.split = opt.split, t.quiet = opt.quiet;
    t.scheduler = opt.schedulers.empty() ? std::string("lpt") : opt.schedulers.front();
    t.acceleration = opt.acceleration, t.ordering = opt.ordering, t.closeness = opt.closeness;
    t.timedIterations = opt.iterations;
    constexpr double kCoarseDefault = 0.007;  // the README's best start at dx 2 mm
    t.coarseDx = opt.coarseStart >= 0 ? opt.coarseStart : (m.numerics.dx < kCoarseDefault ? kCoarseDefault : 0.0);
    std::string ttpCsv;
    try {
      out["time_to_periodic"] = timeToPeriodic(m, t, stop, ttpCsv);
      folder->dir().write("time_to_periodic.csv", ttpCsv);
    } catch (const coupling::Interrupted&) {
      status = "interrupted";
    } catch (const coupling::SimulationError& e) {
      return failed(e.what(), 3);
    } catch (const std::invalid_argument& e) {
      return failed(e.what(), 1);
    } catch (const io::OutputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 4;
    }
    if (!opt.quiet && out.contains("time_to_periodic")) printTimeToPeriodic(out["time_to_periodic"]);
  }
  if (!writeScalingFiles(*folder, csv, out, status, {{"model_file", fs::absolute(file).string()}})) return 4;
  if (status == "interrupted") {
    std::cerr << fmt::format("hemoloop scaling: interrupted; the schedulers measured so far are in {}/\n", opt.out);
    return kInterruptedExit;
  }
  if (!opt.quiet) std::cerr << fmt::format("done: {}/scaling.csv, {}/scaling.json\n", opt.out, opt.out);
  return 0;
}

}  // namespace hemoloop::cli
