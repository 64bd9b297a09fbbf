// Boileau et al. 2015 test 1: the shipped model file against the linear inviscid solution
// Q(x, t) = Q_in(t − x/c0), P = (ρc0/A0) Q (tests/data/boileau2015/single_pulse/).
// The model runs at the paper's Δx = 0.1 cm. What remains at that resolution (0.1–0.35 % RMS,
// growing with x) is mostly physics the linear solution leaves out: the peak travels at
// u + c(A) > c0 (ΔA/A0 ≈ 5e-4), arriving ≈ 0.8 ms early at 7.5 m. At Δx = 0.5 cm the scheme's
// own dispersion dominates (2 % at 7.5 m), so the test also guards the resolution.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>

#include "coupling/Simulation.hpp"
#include "model/ModelLoader.hpp"
#include "support/TestSupport.hpp"

using namespace hemoloop;

namespace {
struct Capture final : coupling::ProbeSink {
  std::vector<double> t;
  std::vector<std::vector<coupling::ProbeValue>> rows;
  void sample(double tt, const std::vector<coupling::ProbeValue>& v) override {
    t.push_back(tt);
    rows.push_back(v);
  }
};
}  // namespace

TEST(SinglePulseBenchmark, MatchesLinearInviscidSolutionWithinOnePercentOfPeak) {
  const auto m = model::loadModelFile(test::sourceDir() + "/models/benchmarks/single_pulse.json");
  coupling::Simulation sim(m);
  Capture cap;
  sim.run(m.run.duration, &cap);

  const auto ref = test::readCsv(test::dataDir() + "/boileau2015/single_pulse/linear_analytic_inviscid.csv");
  const auto xs = ref.numbers("x_m"), ts = ref.numbers("t_s"), qs = ref.numbers("Q_ml_per_s"), ps = ref.numbers("P_Pa");
  const std::map<double, std::string> sites = {{2.5, "x2.5"}, {5.0, "x5"}, {7.5, "x7.5"}};
  for (const auto& [x, probe] : sites) {
    int pi = -1;
    for (std::size_t k = 0; k < m.probes.size(); ++k)
      if (m.probes[k].name == probe) pi = static_cast<int>(k);
    ASSERT_GE(pi, 0) << probe;
    std::vector<double> simQ, simP;
    for (const auto& r : cap.rows) simQ.push_back(r[pi].Q * 1e6), simP.push_back(r[pi].P);
    double eq = 0, ep = 0, qmax = 0, pmax = 0;
    int n = 0;
    for (std::size_t k = 0; k < xs.size(); ++k) {
      if (std::abs(xs[k] - x) > 1e-9) continue;
      const double dq = test::interp(cap.t, simQ, ts[k]) - qs[k];
      const double dp = test::interp(cap.t, simP, ts[k]) - ps[k];
      eq += dq * dq, ep += dp * dp, ++n;
      qmax = std::max(qmax, qs[k]), pmax = std::max(pmax, ps[k]);
    }
    ASSERT_GT(n, 100);
    const double rmsQ = std::sqrt(eq / n) / qmax, rmsP = std::sqrt(ep / n) / pmax;
    std::cout << "x = " << x << " m: RMS error Q " << 100 * rmsQ << " %, P " << 100 * rmsP << " % of peak\n";
    EXPECT_LT(rmsQ, 0.01) << "x = " << x;
    EXPECT_LT(rmsP, 0.01) << "x = " << x;
  }
}
