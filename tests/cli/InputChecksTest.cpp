// The command line's side of the input checks (src/cli/ValidateCommand.cpp, RunCommand.cpp over
// model/Plausibility): warnings printed and the run goes on; --strict refuses; options are checked
// like the file's values; --tol sets the stopping rule of a periodic run.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/TestSupport.hpp"

using namespace hemoloop;
using nlohmann::json;

namespace {

std::string cca() { return test::sourceDir() + "/models/benchmarks/cca.json"; }

/// The carotid with its length given as 12.6 in a file declaring m (meant: cm).
std::string ccaInMetres(const std::string& dir) {
  auto d = json::parse(test::readFile(cca()));
  d["vessels"][0]["length"] = 12.6;
  const std::string f = dir + "/cca_12m.json";
  test::writeFile(f, d.dump());
  return f;
}

void expectAll(const std::string& text, std::initializer_list<const char*> parts) {
  for (const char* p : parts) EXPECT_NE(text.find(p), std::string::npos) << "'" << p << "' not in:\n" << text;
}

}  // namespace

TEST(InputChecks, ValidateReportsEveryShippedModelWithoutWarnings) {
  const auto r = test::runHemoloop("validate --strict '" + test::sourceDir() + "/models/whole_body.json' '" +
                                   test::sourceDir() + "/models/benchmarks/cca.json' '" + test::sourceDir() +
                                   "/models/benchmarks/aortic_bifurcation.json' '" + test::sourceDir() +
                                   "/models/benchmarks/single_pulse.json'");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
}

TEST(InputChecks, AWarningIsPrintedAndStrictMakesItAnError) {
  const auto dir = test::scratchDir("input-checks-strict");
  const auto f = ccaInMetres(dir);
  auto r = test::runHemoloop("validate '" + f + "'");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  expectAll(r.output, {"warning", "/vessels/0/length", "12.6 m", "0.001 to 3 m", "did you mean 12.6 cm?"});
  r = test::runHemoloop("validate --strict '" + f + "'");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  expectAll(r.output, {"error", "/vessels/0/length", "--strict"});
  r = test::runHemoloop("run --strict '" + f + "' --duration 0.01 -q -o '" + dir + "/out'");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  expectAll(r.output, {"/vessels/0/length", "12.6 m"});
  // Without --strict the run goes on, and summary.json keeps the warning.
  r = test::runHemoloop("run '" + f + "' --duration 0.01 -q -o '" + dir + "/out'");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  expectAll(r.output, {"warning", "12.6 m"});
  const auto s = json::parse(test::readFile(dir + "/out/summary.json"));
  ASSERT_EQ(s["model_warnings"].size(), 1u) << s["model_warnings"];
  EXPECT_EQ(s["model_warnings"][0]["path"], "/vessels/0/length");
}

TEST(InputChecks, OptionsAreCheckedLikeTheFile) {
  const auto dir = test::scratchDir("input-checks-options");
  for (const char* bad : {"--duration nan", "--duration 1e300", "--duration 1e-9", "--tol 0", "--tol nan", "--dx 1e-8",
                          "--dx 0.2"}) {  // 0.2 m: longer than the carotid (0.126 m)
    const auto r = test::runHemoloop("run '" + cca() + "' " + bad + " -q -o '" + dir + "'");
    EXPECT_EQ(r.exitCode, 2) << bad << "\n" << r.output;  // a bad command line (README, exit codes)
    const std::string option = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_NE(r.output.find(option), std::string::npos) << bad << ": the message names the option\n" << r.output;
  }
}

TEST(InputChecks, TolSetsTheStoppingRuleOfAPeriodicRun) {
  // The carotid's own tolerance is 1e-5 (tens of cycles); J < 0.01 comes after a few.
  const auto dir = test::scratchDir("input-checks-tol");
  const auto r = test::runHemoloop("run '" + cca() + "' --tol 0.01 -q -o '" + dir + "'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const auto s = json::parse(test::readFile(dir + "/summary.json"));
  EXPECT_EQ(s["tolerance"].get<double>(), 0.01);
  ASSERT_TRUE(s["converged"].get<bool>());
  const auto J = s["J"].get<std::vector<double>>();
  ASSERT_FALSE(J.empty());
  EXPECT_LT(J.back(), 0.01);
  // It stopped at the first cycle below the tolerance, not later.
  for (std::size_t k = 1; k + 1 < J.size(); ++k) EXPECT_GE(J[k], 0.01) << "cycle " << k + 1;
}

TEST(InputChecks, TheRunSaysWhatItWillCostBeforeItStarts) {
  const auto dir = test::scratchDir("input-checks-estimate");
  const auto r = test::runHemoloop("run '" + cca() + "' --duration 0.01 -o '" + dir + "'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  expectAll(r.output, {"grid: 127 nodes", "node updates per simulated second", "of computing per run"});
}
