// `hemoloop scaling` on a small model, and replaying the paper's Table 4: the files and their
// structure.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli/ScalingCommand.hpp"
#include "support/TestSupport.hpp"

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// The aortic bifurcation measured at p = 1, 2 (two iterations each, split 2) and replayed to
/// p = 8, into a fresh folder of its own (ctest runs each test in its own process, in parallel).
fs::path measureBifurcation(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  hemoloop::cli::ScalingOptions o;
  o.model = HEMOLOOP_SOURCE_DIR "/models/benchmarks/aortic_bifurcation.json";
  o.out = d.string();
  o.iterations = 2;
  o.cores = 2;
  o.pMax = 8;
  o.split = 2;
  o.quiet = true;
  EXPECT_EQ(hemoloop::cli::scalingCommand(o), 0);
  return d;
}

json scalingJson(const fs::path& dir) {
  std::ifstream in(dir / "scaling.json");
  return json::parse(in);
}

}  // namespace

// p = 1, 2 are measured, p = 3 … 8 replayed through the simulator; S(1) = T(1)/T(1) = 1 by
// definition, and the p = 2 check compares the simulator with the measured run.
TEST(Scaling, WritesMeasuredAndSimulatedCurves) {
  const fs::path dir = measureBifurcation("hemoloop-scaling-test");
  ASSERT_TRUE(fs::exists(dir / "scaling.csv"));
  const json j = scalingJson(dir);
  for (const char* name : {"sjf", "lpt", "steal"}) {
    ASSERT_TRUE(j["schedulers"].contains(name)) << name;
    const auto& s = j["schedulers"][name];
    ASSERT_EQ(s["p"].size(), 8u);
    for (const char* key : {"S", "E", "C_Loss", "C_Var", "measured"}) EXPECT_EQ(s[key].size(), 8u) << key;
    EXPECT_TRUE(s["measured"][0].get<bool>());
    EXPECT_TRUE(s["measured"][1].get<bool>());
    EXPECT_FALSE(s["measured"][2].get<bool>());
    EXPECT_DOUBLE_EQ(s["S"][0].get<double>(), 1.0);
    EXPECT_GT(j["p2_check"][name]["ratio"].get<double>(), 0.0);
  }
  // Header plus 3 schedulers × 8 rows.
  std::ifstream csv(dir / "scaling.csv");
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  EXPECT_EQ(lines, 1 + 3 * 8);
}

// `hemoloop scaling --costs bench/paper_table4.json`: nothing measured, the paper's algorithms
// replayed at p = 1 … 24 (--p-max below 24 does not shorten it). Checked against arithmetic done
// by hand (tests/parallel/CostProfileTest.cpp derives the two makespans):
//   T(1) = Σ count × cost = 22795.120 s; S = T(1)/T(p); E = S/p in every row;
//   lpt at p = 24: three rounds of R tasks, 3·422.218 = 1266.654 s;
//   M2 at p = 2: 11398.741 s.
namespace {

/// `scaling --costs bench/paper_table4.json --out DIR` with `o` as given otherwise; scaling.json.
json replayTable4(const fs::path& dir, hemoloop::cli::ScalingOptions o) {
  o.costs = HEMOLOOP_SOURCE_DIR "/bench/paper_table4.json";
  o.out = dir.string();
  o.quiet = true;
  EXPECT_EQ(hemoloop::cli::scalingCommand(o), 0);
  std::ifstream in(dir / "scaling.json");
  return json::parse(in);
}

}  // namespace

TEST(ScalingReplay, PaperTable4ForEveryAlgorithm) {
  const fs::path dir = hemoloop::test::scratchDir("scaling-replay");
  hemoloop::cli::ScalingOptions o;
  o.pMax = 8;
  const json j = replayTable4(dir, o);
  ASSERT_TRUE(j.contains("replay"));
  EXPECT_NEAR(j["replay"]["serial_s"].get<double>(), 22795.120, 1e-9);
  EXPECT_DOUBLE_EQ(j["replay"]["overhead_s"].get<double>(), 0.0);
  EXPECT_EQ(j["p_max"], 24);
  EXPECT_FALSE(j.contains("cores_measured"));
  const std::vector<std::string> names{"M1", "M2", "M4", "M8", "M16", "lpt", "steal"};
  EXPECT_EQ(j["schedulers"].size(), names.size());
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(j["schedulers"].contains(name));
    const auto& s = j["schedulers"][name];
    ASSERT_EQ(s["p"].size(), 24u);
    for (int p = 1; p <= 24; ++p) {
      const double T = s["makespan_s"][p - 1].get<double>(), S = s["S"][p - 1].get<double>();
      EXPECT_FALSE(s["measured"][p - 1].get<bool>());
      EXPECT_EQ(s["p"][p - 1], p);
      EXPECT_NEAR(S, 22795.120 / T, 1e-9 * S);
      EXPECT_NEAR(s["E"][p - 1].get<double>(), S / p, 1e-12);
    }
    EXPECT_NEAR(s["makespan_s"][0].get<double>(), 22795.120, 1e-8);
  }
  EXPECT_NEAR(j["schedulers"]["lpt"]["makespan_s"][23].get<double>(), 1266.654, 1e-9);
  EXPECT_NEAR(j["schedulers"]["M2"]["makespan_s"][1].get<double>(), 11398.741, 1e-8);
  EXPECT_EQ(j["schedulers"]["M16"]["split"], 16);
  // Header plus 7 curves × 24 rows, every row a replay (measured = 0).
  std::ifstream csv(dir / "scaling.csv");
  int lines = 0, replayed = 0;
  for (std::string l; std::getline(csv, l);) {
    ++lines;
    if (l.rfind("M2,2,", 0) == 0) {
      EXPECT_EQ(l.substr(0, 15), "M2,2,0,11398.7,");
    }
    const auto c1 = l.find(','), c2 = l.find(',', c1 + 1);
    replayed += l.substr(c2 + 1, 2) == "0,";
  }
  EXPECT_EQ(lines, 1 + 7 * 24);
  EXPECT_EQ(replayed, 7 * 24);
}

// --overhead o replaces the file's overhead_s: every one of the 188 unsplit tasks pays it, so
// T(1) = 22795.120 + 188·o; --p-max beyond 24 extends the curves.
TEST(ScalingReplay, OverheadAndPMax) {
  hemoloop::cli::ScalingOptions o;
  o.pMax = 30;
  o.overhead = 2.5;
  o.schedulers = {"lpt"};
  const json j = replayTable4(hemoloop::test::scratchDir("scaling-replay-overhead"), o);
  EXPECT_NEAR(j["replay"]["serial_s"].get<double>(), 22795.120 + 188 * 2.5, 1e-9);
  EXPECT_EQ(j["schedulers"].size(), 1u);
  EXPECT_EQ(j["schedulers"]["lpt"]["p"].size(), 30u);
  o.overhead = -1;  // the command line refuses it too; the command itself must not run on it
  o.costs = HEMOLOOP_SOURCE_DIR "/bench/paper_table4.json";
  o.out = hemoloop::test::scratchDir("scaling-replay-overhead-bad");
  o.quiet = true;
  EXPECT_EQ(hemoloop::cli::scalingCommand(o), 1);
}

// A bad cost profile: exit 1, the file, the JSON path and the value named, nothing written.
TEST(ScalingReplay, BadCostsFileIsRefused) {
  const std::string dir = hemoloop::test::scratchDir("scaling-replay-bad");
  const std::string file = dir + "/costs.json";
  hemoloop::test::writeFile(file, R"({"tasks": [{"kind": "R", "count": 53, "cost_s": -422.218}]})");
  const auto r = hemoloop::test::runHemoloop("scaling --costs '" + file + "' --out '" + dir + "/out' -q");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  for (const std::string& s : std::vector<std::string>{file, "/tasks/0/cost_s", "-422.218", ">= 0"})
    EXPECT_NE(r.output.find(s), std::string::npos) << "missing '" << s << "' in:\n" << r.output;
  EXPECT_FALSE(fs::exists(dir + "/out/scaling.json"));
}

// The content of scaling.json, not only its shape: E = S/p in every row; measured rows
// S(p) = T(1)/T(p) from their own makespans; replayed rows 1 ≤ S ≤ p (a list schedule of the
// measured task times can neither lose to one worker nor beat p of them); and the schedule
// simulator's p = 2 makespan, replayed from the p = 1 task times, against the measured p = 2 run.
// The replay has no synchronisation and no contention, so it predicts at most the measured time
// on a quiet machine (ratio ≤ 1) and about half of it when the second core is busy; above 1 when
// the p = 1 measurement was the disturbed one (iterations of ~20 ms: one lost time slice is
// 10–20 %). Measured ratio predicted/measured on the shared 2-core development machine (load
// 3.6–8, 8 runs alone, 1 under ctest -j2): sjf 0.67–1.14, lpt 0.41–1.23, steal 0.49–0.61.
// Band 0.2–2.0, about half the lowest and 1.6× the highest measured: a coarse check that
// catches a replay off by a factor 2–5 or more (mis-scaled task times, p taken wrong). Issue 5's
// 10 % needs a quiet machine and the whole body; it is not tested here (README "Validation").
TEST(Scaling, CurvesAreConsistentAndTheSimulatorPredictsTheMeasuredP2Run) {
  const json j = scalingJson(measureBifurcation("hemoloop-scaling-content-test"));
  for (const char* name : {"sjf", "lpt", "steal"}) {
    const auto& s = j["schedulers"][name];
    ASSERT_EQ(s["p"].size(), 8u) << name;
    const double T1 = s["makespan_s"][0].get<double>();
    ASSERT_GT(T1, 0.0) << name;
    for (std::size_t i = 0; i < 8; ++i) {
      const double p = s["p"][i].get<double>(), S = s["S"][i].get<double>(), E = s["E"][i].get<double>();
      const double T = s["makespan_s"][i].get<double>();
      EXPECT_NEAR(E, S / p, 1e-12 * S) << name << " p = " << p;
      if (s["measured"][i].get<bool>()) {
        EXPECT_NEAR(S, T1 / T, 1e-12 * S) << name << " p = " << p;
      } else {
        EXPECT_GE(S, 1.0 - 1e-12) << name << " p = " << p;
        EXPECT_LE(S, p + 1e-12) << name << " p = " << p;
      }
    }
    const auto& c = j["p2_check"][name];
    const double predicted = c["predicted_s"].get<double>(), measured = c["measured_s"].get<double>();
    EXPECT_DOUBLE_EQ(measured, s["makespan_s"][1].get<double>()) << name;
    EXPECT_NEAR(c["ratio"].get<double>(), predicted / measured, 1e-12) << name;
    EXPECT_GE(predicted / measured, 0.2) << name;
    EXPECT_LE(predicted / measured, 2.0) << name;
    std::cout << name << ": p = 2 makespan simulated " << predicted << " s, measured " << measured << " s, ratio "
              << predicted / measured << "\n";
  }
}

// `scaling --time-to-periodic` on the aortic bifurcation (dx 4 mm, coarse start 8 mm): the
// structure of scaling.json's "time_to_periodic" and time_to_periodic.csv, and what follows from
// the definitions, each recomputed here from the block's own measured inputs:
//   T_iter(p)   = N_coarse · T_coarse_cycle(p) + N_iter · T_iteration(p),
//   T_mono(p)   = N_mono · T_cycle(p), from the coarse start N_coarse · T_coarse_cycle(p) + N · T_cycle(p),
//   the answer  = the first p where T_iter < the faster marcher;
// and checks against independent measurements: the parts of the cost pass add up to no more than
// the measured cycle, and the marcher's cycle model (the LPT makespans of the couplers' advances,
// the vessels and the couplers' solves from the cost pass, + r/p + the fork–join microbenchmark's
// rounds) predicts the measured p = 2 cycle.
TEST(Scaling, TimeToPeriodicOfIterationAndMonolithicMarcher) {
  const fs::path d = hemoloop::test::scratchDir("scaling-time-to-periodic");
  hemoloop::cli::ScalingOptions o;
  o.model = HEMOLOOP_SOURCE_DIR "/models/benchmarks/aortic_bifurcation.json";
  o.out = d.string();
  o.iterations = 2;
  o.cores = 2;
  o.pMax = 16;
  o.dx = 0.004;
  o.schedulers = {"lpt"};
  o.timeToPeriodic = true;
  o.coarseStart = 0.008;
  o.quiet = true;
  ASSERT_EQ(hemoloop::cli::scalingCommand(o), 0);
  const json j = scalingJson(d);
  ASSERT_TRUE(j.contains("time_to_periodic"));
  const auto& t = j["time_to_periodic"];
  const auto& c = t["curves"];
  for (const char* key : {"p", "measured", "iteration_s", "monolithic_s", "monolithic_coarse_start_s",
                          "iteration_simulated_s", "monolithic_simulated_s", "monolithic_coarse_start_simulated_s"})
    ASSERT_EQ(c[key].size(), 16u) << key;
  EXPECT_TRUE(t["reference"]["converged"].get<bool>());
  // Boileau's bifurcation from a coarse start is within 0.5 % from the first iteration at dx 1 mm
  // (README); at 4 mm within 1 % in a few iterations. The marcher from its default start needs
  // several cycles (the Windkessels charge).
  const int nIter = t["iteration"]["iterations_to_closeness"].get<int>();
  const int nMono = t["monolithic"]["cycles_to_closeness"].get<int>();
  const int nMonoCoarse = t["monolithic"]["cycles_to_closeness_from_coarse_start"].get<int>();
  const int nCoarse = t["coarse_start"]["cycles"].get<int>();
  EXPECT_GE(nIter, 1);
  EXPECT_LE(nIter, 5);
  EXPECT_GE(nMono, 2);
  EXPECT_GE(nMonoCoarse, 1);
  const auto& mono = t["monolithic"];
  const auto& coarse = t["coarse_start"];
  auto at = [](const json& a, int p) { return a[std::size_t(p - 1)].get<double>(); };
  std::optional<int> beats;
  for (int p = 1; p <= 16; ++p) {
    SCOPED_TRACE(p);
    const bool measured = c["measured"][std::size_t(p - 1)].get<bool>();
    EXPECT_EQ(measured, p <= 2);
    const double cycle = measured ? at(mono["measured_cycle_s"], p) : at(mono["simulated_cycle_s"], p);
    const double coarseT =
        nCoarse * (measured ? at(coarse["measured_cycle_s"], p) : at(coarse["simulated_cycle_s"], p));
    const double iter =
        measured ? at(t["iteration"]["measured_iteration_s"], p) : at(t["iteration"]["simulated_iteration_s"], p);
    const double ti = at(c["iteration_s"], p), tm = at(c["monolithic_s"], p),
                 tmc = at(c["monolithic_coarse_start_s"], p);
    EXPECT_NEAR(ti, coarseT + nIter * iter, 1e-12 * ti);
    EXPECT_NEAR(tm, nMono * cycle, 1e-12 * tm);
    EXPECT_NEAR(tmc, coarseT + nMonoCoarse * cycle, 1e-12 * tmc);
    if (!beats && ti < std::min(tm, tmc)) beats = p;
  }
  const auto& answer = t["answer"]["iteration_beats_monolithic_from_p"];
  EXPECT_EQ(answer.is_null(), !beats.has_value());
  if (beats) {
    EXPECT_EQ(answer.get<int>(), *beats);
  }
  // The cost pass steps each vessel with its ends held: about the real cycle's node updates (its
  // sub-step counts follow the pulse a little differently); its seconds are scaled by the ratio.
  const double ratio = mono["cost_pass_node_update_ratio"].get<double>();
  EXPECT_GT(ratio, 0.8);
  EXPECT_LT(ratio, 1.25);
  // The parts timed alone (vessels, couplers' advances and solves) add up to no more than the
  // measured p = 1 cycle they are part of; measured 24–54 % of it here (the rest: the marcher's
  // loop, checks, recording, cache misses); 88–97 % on the whole body at dx 2 mm (README).
  const double parts = mono["vessel_seconds"].get<double>() + mono["coupler_advance_seconds"].get<double>() +
                       mono["coupler_solve_seconds"].get<double>();
  EXPECT_GT(parts, 0.0);
  EXPECT_LT(parts, 1.1 * at(mono["measured_cycle_s"], 1));
  // The cycle model against the measured p = 2 cycle, which it was not fitted to (r comes from
  // p = 1, b(2) from the microbenchmark). Measured simulated/measured on the shared 2-core machine
  // (load 2.5–9.6, alone and under ctest -j2): 0.46–1.23; the marcher synchronises ~15,000 times a
  // cycle here, so a busy second core slows the measured run most. Band 0.2–2.0, as the scheduler
  // curves' check above: it catches a model off by a factor 2–5 (costs mis-scaled, rounds
  // miscounted), not a 10 % error. (The iteration's replay at p = 2 is that check's.)
  const double cyc2 = at(mono["simulated_cycle_s"], 2) / at(mono["measured_cycle_s"], 2);
  std::cout << "p = 2 monolithic cycle simulated/measured " << cyc2 << "\n";
  EXPECT_GE(cyc2, 0.2);
  EXPECT_LE(cyc2, 2.0);
  std::ifstream csv(d / "time_to_periodic.csv");
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  EXPECT_EQ(lines, 1 + 16);
}

// --time-to-periodic measures p = 1 and 2: one core is refused up front (exit 1, nothing written).
TEST(Scaling, TimeToPeriodicNeedsTwoCores) {
  const std::string dir = hemoloop::test::scratchDir("scaling-time-to-periodic-one-core");
  const auto r = hemoloop::test::runHemoloop("scaling '" HEMOLOOP_SOURCE_DIR
                                             "/models/benchmarks/aortic_bifurcation.json' --time-to-periodic "
                                             "--cores 1 --out '" +
                                             dir + "/out' -q");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("--time-to-periodic needs --cores 2"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/out/scaling.json"));
}
