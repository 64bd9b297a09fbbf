// First pass of an indicator-dilution curve (src/analysis/IndicatorDilution): recovered from an
// exact gamma variate, and separated from a recirculation that follows it.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "analysis/IndicatorDilution.hpp"

using hemoloop::analysis::firstPass;
using hemoloop::analysis::FirstPassOptions;

namespace {
double gammaVariate(double t, double K, double t0, double alpha, double beta) {
  return t > t0 ? K * std::pow(t - t0, alpha) * std::exp(-(t - t0) / beta) : 0.0;
}
// ∫ K (t − t₀)^α e^{−(t−t₀)/β} dt = K β^{α+1} Γ(α+1); its mean time t₀ + (α+1)β.
double gammaArea(double K, double alpha, double beta) { return K * std::pow(beta, alpha + 1) * std::tgamma(alpha + 1); }
}  // namespace

TEST(IndicatorDilution, AnExactGammaVariateIsRecovered) {
  const double K = 2.0, t0 = 2.0, alpha = 3.0, beta = 1.5;
  std::vector<double> t, c;
  for (int i = 0; i <= 600; ++i) t.push_back(0.05 * i), c.push_back(gammaVariate(t.back(), K, t0, alpha, beta));
  FirstPassOptions o;
  o.injectionTime = 0.5;
  const auto p = firstPass(t, c, o);
  ASSERT_TRUE(p.fitted);
  EXPECT_NEAR(p.t0, t0, 1e-4);
  EXPECT_NEAR(p.alpha, alpha, 1e-4 * alpha);
  EXPECT_NEAR(p.beta, beta, 1e-4 * beta);
  EXPECT_NEAR(p.area, gammaArea(K, alpha, beta), 1e-5 * gammaArea(K, alpha, beta));
  EXPECT_NEAR(p.meanTransit, t0 + (alpha + 1) * beta - 0.5, 1e-4);
  EXPECT_NEAR(p.peakTime, t0 + alpha * beta, 0.05);  // the mode of the gamma variate, to a sample
  EXPECT_LT(p.fitResidual, 1e-8);
}

// A first pass followed 9 s later by a recirculation of a third of its area, on a baseline: the
// fit keeps the first pass (area and mean transit time within 2 %) where the raw integral of the
// whole curve is a third too large.
TEST(IndicatorDilution, RecirculationIsSeparatedFromTheFirstPass) {
  const double K = 1.0, t0 = 3.0, alpha = 2.5, beta = 1.2, base = 0.4;
  const double A1 = gammaArea(K, alpha, beta);
  const double alpha2 = 4.0, beta2 = 2.0, K2 = A1 / 3.0 / gammaArea(1.0, alpha2, beta2);
  std::vector<double> t, c;
  double raw = 0;
  for (int i = 0; i <= 1200; ++i) {
    t.push_back(0.05 * i);
    const double first = gammaVariate(t.back(), K, t0, alpha, beta),
                 second = gammaVariate(t.back(), K2, t0 + 9.0, alpha2, beta2);
    c.push_back(base + first + second);
    raw += 0.05 * (first + second);
  }
  FirstPassOptions o;
  o.baseline = base;
  const auto p = firstPass(t, c, o);
  ASSERT_TRUE(p.fitted);
  EXPECT_NEAR(p.area, A1, 0.02 * A1);
  EXPECT_NEAR(p.meanTransit, t0 + (alpha + 1) * beta, 0.02 * (t0 + (alpha + 1) * beta));
  EXPECT_GT(raw, 1.3 * A1);
}

TEST(IndicatorDilution, BadCurvesAreRefused) {
  const std::vector<double> t = {0, 1, 2, 3, 4, 5, 6, 7, 8}, flat(9, 0.0);
  EXPECT_THROW(firstPass(t, flat), std::invalid_argument);
  EXPECT_THROW(firstPass(t, std::vector<double>(8, 1.0)), std::invalid_argument);
  std::vector<double> nan(9, 1.0);
  nan[4] = NAN;
  EXPECT_THROW(firstPass(t, nan), std::invalid_argument);
  const std::vector<double> back = {0, 1, 2, 2, 4, 5, 6, 7, 8}, bump = {0, 0, 1, 3, 1, 0.5, 0.2, 0.1, 0};
  EXPECT_THROW(firstPass(back, bump), std::invalid_argument);
  // A curve cut before it falls below the fit fraction: measured, not fitted.
  const std::vector<double> rising = {0, 0, 0.1, 0.5, 1, 2, 3, 4, 5};
  const auto p = firstPass(t, rising);
  EXPECT_FALSE(p.fitted);
  EXPECT_EQ(p.peak, 5.0);
  EXPECT_EQ(p.appearance, 3.0);  // the first sample above 2 % of the peak (0.1)
}

// The fitted peak is the gamma variate's mode, t₀ + αβ, of value K (αβ)^α e^(−α).
TEST(IndicatorDilution, TheFittedPeakIsTheGammaVariatesMode) {
  const double K = 2.0, t0 = 2.0, alpha = 3.0, beta = 1.5;
  std::vector<double> t, c;
  for (int i = 0; i <= 600; ++i) t.push_back(0.05 * i), c.push_back(gammaVariate(t.back(), K, t0, alpha, beta));
  const auto p = firstPass(t, c);
  ASSERT_TRUE(p.fitted);
  const double mode = t0 + alpha * beta;
  EXPECT_NEAR(p.fitPeakTime, mode, 1e-4);
  EXPECT_NEAR(p.fitPeak, gammaVariate(mode, K, t0, alpha, beta), 1e-5 * gammaVariate(mode, K, t0, alpha, beta));
}

// A first pass that pulsates with every beat (the aortic root: c × (1 + 0.3 sin(2π t / 1 s + φ))):
// over ten phases φ of the beat the largest sample lands on different beats, its time spreading
// over more than half a second, while the fitted peak's time stays within 2 % of the underlying
// gamma variate's mode and its value within 1 % from one phase to another: a criterion that two
// runs can be compared by (issue 15: peak times within 2 %). The value itself is not the mode's:
// the fit's c² weights lean towards the pulsation's crests (here +6 %), the same in both runs.
TEST(IndicatorDilution, TheFittedPeakAveragesThePulsationOut) {
  const double K = 2.0, t0 = 2.0, alpha = 3.0, beta = 1.5, mode = t0 + alpha * beta;
  const double pi = std::acos(-1.0);
  double rawMin = 1e9, rawMax = -1e9, fitMin = 1e9, fitMax = -1e9;
  for (int k = 0; k < 10; ++k) {
    const double phi = 2 * pi * k / 10.0;
    std::vector<double> t, c;
    for (int i = 0; i <= 3000; ++i) {
      t.push_back(0.01 * i);
      c.push_back(gammaVariate(t.back(), K, t0, alpha, beta) * (1 + 0.3 * std::sin(2 * pi * t.back() + phi)));
    }
    const auto p = firstPass(t, c);
    ASSERT_TRUE(p.fitted) << "phase " << k;
    EXPECT_NEAR(p.fitPeakTime, mode, 0.02 * mode) << "phase " << k;
    rawMin = std::min(rawMin, p.peakTime), rawMax = std::max(rawMax, p.peakTime);
    fitMin = std::min(fitMin, p.fitPeak), fitMax = std::max(fitMax, p.fitPeak);
  }
  EXPECT_GT(rawMax - rawMin, 0.5);
  EXPECT_LT(fitMax - fitMin, 0.01 * fitMin);
}
