// `hemoloop scaling` on a small model: the files and their structure.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/ScalingCommand.hpp"

using nlohmann::json;
namespace fs = std::filesystem;

// p = 1, 2 are measured, p = 3 … 8 replayed through the simulator; S(1) = T(1)/T(1) = 1 by
// definition, and the p = 2 check compares the simulator with the measured run.
TEST(Scaling, WritesMeasuredAndSimulatedCurves) {
  const fs::path dir = fs::temp_directory_path() / "hemoloop-scaling-test";
  fs::remove_all(dir);
  hemoloop::cli::ScalingOptions o;
  o.model = HEMOLOOP_SOURCE_DIR "/models/benchmarks/aortic_bifurcation.json";
  o.out = dir.string();
  o.iterations = 2;
  o.cores = 2;
  o.pMax = 8;
  o.split = 2;
  o.quiet = true;
  ASSERT_EQ(hemoloop::cli::scalingCommand(o), 0);
  ASSERT_TRUE(fs::exists(dir / "scaling.csv"));
  std::ifstream in(dir / "scaling.json");
  const json j = json::parse(in);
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
  const fs::path dir = fs::temp_directory_path() / "hemoloop-scaling-content-test";
  fs::remove_all(dir);
  hemoloop::cli::ScalingOptions o;
  o.model = HEMOLOOP_SOURCE_DIR "/models/benchmarks/aortic_bifurcation.json";
  o.out = dir.string();
  o.iterations = 2;
  o.cores = 2;
  o.pMax = 8;
  o.split = 2;
  o.quiet = true;
  ASSERT_EQ(hemoloop::cli::scalingCommand(o), 0);
  std::ifstream in(dir / "scaling.json");
  const json j = json::parse(in);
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
