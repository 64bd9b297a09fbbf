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
