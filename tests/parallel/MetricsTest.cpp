// C_Loss, C_Var, S, E on hand-computed cases (definitions in Metrics.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "parallel/Metrics.hpp"

using namespace hemoloop::parallel;

// T = {1,1,1,1}: mean = max = 1 → C_Loss = 0; every deviation 0 → C_Var = 0.
TEST(MetricsBalance, EqualLoadsAreBalanced) {
  const std::vector<double> t{1, 1, 1, 1};
  EXPECT_DOUBLE_EQ(cLoss(t), 0.0);
  EXPECT_DOUBLE_EQ(cVar(t), 0.0);
}

// T = {2,1}: mean 1.5, max 2 → C_Loss = (1 − 1.5/2)·100 = 25 %;
// C_Var = sqrt(((0.5/1.5)² + (0.5/1.5)²)/2)·100 = 100/3 = 33.33 %.
TEST(MetricsBalance, TwoWorkers) {
  const std::vector<double> t{2, 1};
  EXPECT_NEAR(cLoss(t), 25.0, 1e-12);
  EXPECT_NEAR(cVar(t), 100.0 / 3.0, 1e-12);
}

// T = {4,2,2,0}: mean 2, max 4 → C_Loss = 50 %;
// relative deviations {1,0,0,−1} → C_Var = sqrt(2/4)·100 = 70.71 %.
TEST(MetricsBalance, IdleWorker) {
  const std::vector<double> t{4, 2, 2, 0};
  EXPECT_NEAR(cLoss(t), 50.0, 1e-12);
  EXPECT_NEAR(cVar(t), std::sqrt(0.5) * 100.0, 1e-12);
}

// No load at all is defined as balanced; no workers or a negative time is an error.
TEST(MetricsBalance, DegenerateInput) {
  const std::vector<double> zeros{0, 0, 0};
  EXPECT_DOUBLE_EQ(cLoss(zeros), 0.0);
  EXPECT_DOUBLE_EQ(cVar(zeros), 0.0);
  EXPECT_THROW(cLoss(std::vector<double>{}), std::invalid_argument);
  EXPECT_THROW(cVar(std::vector<double>{1, -1}), std::invalid_argument);
}

// T(1) = 10, T(4) = 4 → S = 2.5, E = 2.5/4 = 0.625; T(1) = T(1) → S = E = 1.
TEST(MetricsScaling, SpeedupAndEfficiency) {
  EXPECT_DOUBLE_EQ(speedup(10.0, 4.0), 2.5);
  EXPECT_DOUBLE_EQ(efficiency(10.0, 4.0, 4), 0.625);
  EXPECT_DOUBLE_EQ(speedup(3.0, 3.0), 1.0);
  EXPECT_DOUBLE_EQ(efficiency(3.0, 3.0, 1), 1.0);
  EXPECT_THROW(speedup(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(efficiency(1.0, 1.0, 0), std::invalid_argument);
}
