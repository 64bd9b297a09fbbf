#include "cli/ScalingCommand.hpp"

#include <algorithm>
#include <filesystem>
#include <optional>
#include <fmt/format.h>
#include <iostream>
#include <thread>

#include "cli/RunCommand.hpp"
#include "cli/RunFolder.hpp"
#include "cli/StopSignal.hpp"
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
  json j = {{"scheduler", it.options().scheduler}, {"threads", it.options().threads}, {"split", it.options().split},
            {"tasks", it.tasks().size()}, {"exchange", it.options().exchange},
            {"volume_correction", it.options().volumeCorrection}, {"target_volume_ml", it.targetVolume() * 1e6}};
  json rows = json::array();
  for (const auto& t : it.timings())
    rows.push_back({{"iteration", t.iteration}, {"makespan_s", t.makespan}, {"task_seconds", t.taskSeconds},
                    {"S", t.speedup}, {"E", t.efficiency}, {"C_Loss", t.cLoss}, {"C_Var", t.cVar},
                    {"busy_s", t.report.busySeconds}, {"volume_ml", t.volume * 1e6},
                    {"volume_shift_Pa", t.volumeShift},
                    {"kind_seconds", {{"F", t.kindSeconds[0]}, {"C", t.kindSeconds[1]}, {"H", t.kindSeconds[2]}, {"R", t.kindSeconds[3]}}}});
  j["iterations"] = rows;
  return j;
}

int scalingCommand(const ScalingOptions& opt) {
  const std::atomic<bool>& stop = installStopSignals();
  const std::string file = opt.model.empty() ? defaultModelPath() : opt.model;
  model::Model m;
  try {
    m = model::loadModelFile(file);
  } catch (const model::ModelError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  if (!m.run.period) {
    std::cerr << "error: " << file << ": scaling needs a periodic model (run.period_s)\n";
    return 1;
  }
  std::vector<std::string> names = opt.schedulers.empty() ? parallel::schedulerNames() : opt.schedulers;
  for (const auto& n : names) {
    try {
      (void)parallel::makeScheduler(n);
    } catch (const std::invalid_argument& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
  }
  const int cores = opt.cores > 0 ? opt.cores : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int pMax = std::max(opt.pMax, cores);
  std::optional<RunFolder> folder;
  try {
    folder.emplace(opt.out, opt.overwrite, false);
    folder->setStatus("running", {{"command", "scaling"}, {"model_file", fs::absolute(file).string()}});
  } catch (const io::OutputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 4;
  }
  json out = {{"model", m.name}, {"model_file", fs::absolute(file).string()}, {"split", opt.split},
              {"iterations_per_measurement", opt.iterations}, {"cores_measured", cores}, {"p_max", pMax}};
  json scheds = json::object(), check = json::object();
  std::string csv;  // written with scaling.json at the end, atomically
  csv += "scheduler,p,measured,makespan_s,S,E,C_Loss,C_Var\n";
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
          std::cerr << fmt::format("  {:<5} p = {:2d}: T = {:.3f} s, C_Loss = {:.1f} %\n", name, p, measured.back().makespan,
                                   measured.back().cLoss);
      }
    } catch (const coupling::SimulationError& e) {
      std::cerr << "error: " << e.what() << "\n";
      try {
        folder->setStatus("failed", {{"command", "scaling"}, {"error", e.what()}});
      } catch (const io::OutputError&) {  // the error above is the one to report
      }
      return 3;
    }
    if (stop.load()) {
      status = "interrupted";
      break;
    }
    const auto sched = parallel::makeScheduler(name);
    const auto sim = parallel::ScheduleSimulator::fromReport(measured.front().report);
    const auto pred = sim.sweep(*sched, pMax);
    json s = {{"p", json::array()}, {"S", json::array()}, {"E", json::array()}, {"C_Loss", json::array()},
              {"C_Var", json::array()}, {"measured", json::array()}, {"makespan_s", json::array()}};
    const double T1 = measured.front().makespan;
    for (int p = 1; p <= pMax; ++p) {
      const bool meas = p <= cores;
      double T, S, E, cl, cv;
      if (meas) {
        const auto& t = measured[static_cast<std::size_t>(p - 1)];
        T = t.makespan, S = parallel::speedup(T1, T), E = parallel::efficiency(T1, T, p);
        cl = t.cLoss, cv = t.cVar;
      } else {
        const auto& q = pred[static_cast<std::size_t>(p - 1)];
        T = q.makespanSeconds, S = q.speedup, E = q.efficiency, cl = q.cLoss, cv = q.cVar;
      }
      s["p"].push_back(p), s["S"].push_back(S), s["E"].push_back(E), s["C_Loss"].push_back(cl), s["C_Var"].push_back(cv);
      s["measured"].push_back(meas), s["makespan_s"].push_back(T);
      csv += fmt::format("{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", name, p, meas ? 1 : 0, T, S, E, cl, cv);
    }
    scheds[name] = s;
    if (cores >= 2) {
      const double predicted = pred[1].makespanSeconds, meas2 = measured[1].makespan;
      check[name] = {{"predicted_s", predicted}, {"measured_s", meas2}, {"ratio", meas2 > 0 ? predicted / meas2 : 0.0}};
      if (!opt.quiet)
        std::cout << fmt::format("{}: simulator p=2 makespan {:.4f} s, measured {:.4f} s, ratio predicted/measured = {:.3f}\n",
                                 name, predicted, meas2, meas2 > 0 ? predicted / meas2 : 0.0);
    }
  }
  out["schedulers"] = scheds;
  out["p2_check"] = check;
  out["status"] = status;
  try {
    folder->dir().write("scaling.csv", csv);
    io::writeJsonAtomically(folder->dir(), "scaling.json", out);
    folder->setStatus(status, {{"command", "scaling"}, {"model_file", fs::absolute(file).string()}});
  } catch (const io::OutputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 4;
  }
  if (status == "interrupted") {
    std::cerr << fmt::format("hemoloop scaling: interrupted; the schedulers measured so far are in {}/\n", opt.out);
    return kInterruptedExit;
  }
  if (!opt.quiet) std::cerr << fmt::format("done: {}/scaling.csv, {}/scaling.json\n", opt.out, opt.out);
  return 0;
}

}  // namespace hemoloop::cli
