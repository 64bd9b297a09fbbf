// Long runs survive being killed: checkpoints at cycle boundaries, bit-identical resume,
// SIGINT/SIGTERM leave a checkpoint and exit cleanly.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "support/TestSupport.hpp"

using namespace hemoloop::test;
namespace fs = std::filesystem;

namespace {

/// Starts `hemoloop run ...` in the background, waits until DIR/checkpoint.json exists (the run is
/// then inside its next cycle), and sends `sig`. Returns the exit status.
int runAndSignal(const std::vector<std::string>& args, const std::string& dir, int sig) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string bin = HEMOLOOP_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (!fs::exists(dir + "/checkpoint.json") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // well inside the next cycle
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

}  // namespace

TEST(Resume, KilledDefaultRunResumesToBitIdenticalResults) {
  // The built-in whole-body model, capped at 3 cycles: once uninterrupted, once killed with
  // SIGKILL in the middle of cycle 2 (after the checkpoint of cycle 1) and resumed.
  const std::string a = scratchDir("resume/whole-a"), b = scratchDir("resume/whole-b");
  auto r = runHemoloop("run --out '" + a + "' --cycles 3 -q");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const int st = runAndSignal({"run", "--out", b, "--cycles", "3", "-q"}, b, SIGKILL);
  ASSERT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL) << "the run finished before it could be killed";
  ASSERT_FALSE(fs::exists(b + "/summary.json")) << "killed before writing results";
  r = runHemoloop("run --resume '" + b + "' -q");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const char* f : {"probes.csv", "heart.csv", "beds.csv"}) {
    // readFile gives "" for a missing file: two missing files must not pass as equal.
    const std::string fa = readFile(a + "/" + f);
    ASSERT_FALSE(fa.empty()) << a << "/" << f << " missing or empty";
    EXPECT_TRUE(fa == readFile(b + "/" + f)) << f;
  }
  // The work counts cover the whole run, not only what ran after the resume.
  const auto sa = nlohmann::json::parse(readFile(a + "/summary.json")), sb = nlohmann::json::parse(readFile(b + "/summary.json"));
  for (const char* k : {"time_steps", "node_updates", "cycles"}) EXPECT_EQ(sa[k], sb[k]) << k;
}

TEST(Resume, SigintLeavesACheckpointAndExitsCleanly) {
  const std::string model = sourceDir() + "/models/benchmarks/aortic_bifurcation.json";
  const std::string a = scratchDir("resume/bif-a"), b = scratchDir("resume/bif-b");
  auto r = runHemoloop("run '" + model + "' --out '" + a + "' -q");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const int st = runAndSignal({"run", model, "--out", b, "-q"}, b, SIGINT);
  ASSERT_TRUE(WIFEXITED(st)) << "SIGINT must end the run through its own exit, not the signal";
  EXPECT_EQ(WEXITSTATUS(st), 130);
  EXPECT_TRUE(fs::exists(b + "/checkpoint.bin"));
  r = runHemoloop("run --resume '" + b + "' -q");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string pa = readFile(a + "/probes.csv");
  ASSERT_FALSE(pa.empty()) << a << "/probes.csv missing or empty";
  EXPECT_TRUE(pa == readFile(b + "/probes.csv"));
}

TEST(Resume, MissingOrCorruptCheckpointIsAClearError) {
  const std::string d = scratchDir("resume/corrupt");
  auto r = runHemoloop("run --resume '" + d + "' -q");
  EXPECT_EQ(r.exitCode, 4);
  EXPECT_NE(r.output.find("no checkpoint"), std::string::npos) << r.output;
  writeFile(d + "/checkpoint.json", "{}");
  writeFile(d + "/checkpoint.bin", "garbage");
  r = runHemoloop("run --resume '" + d + "' -q");
  EXPECT_EQ(r.exitCode, 4);
  EXPECT_NE(r.output.find("checkpoint"), std::string::npos) << r.output;
}
