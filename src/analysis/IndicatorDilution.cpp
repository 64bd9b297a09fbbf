#include "analysis/IndicatorDilution.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

namespace hemoloop::analysis {

namespace {

struct Fit {
  double t0, lnK, alpha, beta, sse;
  bool ok;
};

// ln c = ln K + α ln(t − t₀) − (t − t₀)/β, weighted by c², for a given t₀.
Fit fitGivenT0(const std::vector<double>& t, const std::vector<double>& c, std::size_t first, std::size_t last,
               double t0) {
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  int used = 0;
  for (std::size_t i = first; i <= last; ++i) {
    if (t[i] <= t0 || c[i] <= 0) continue;
    const Eigen::Vector3d row(1.0, std::log(t[i] - t0), -(t[i] - t0));
    const double w = c[i] * c[i];
    N += w * row * row.transpose();
    r += w * row * std::log(c[i]);
    ++used;
  }
  Fit f{t0, 0, 0, 0, std::numeric_limits<double>::infinity(), false};
  if (used < 4) return f;
  const Eigen::Vector3d x = N.ldlt().solve(r);
  if (!x.allFinite() || x[1] <= 0 || x[2] <= 0) return f;
  f.lnK = x[0], f.alpha = x[1], f.beta = 1.0 / x[2], f.ok = true;
  f.sse = 0;
  for (std::size_t i = first; i <= last; ++i) {
    const double model = t[i] > t0 ? std::exp(f.lnK + f.alpha * std::log(t[i] - t0) - (t[i] - t0) / f.beta) : 0.0;
    f.sse += (model - c[i]) * (model - c[i]);
  }
  return f;
}

}  // namespace

FirstPass firstPass(const std::vector<double>& t, const std::vector<double>& cIn, const FirstPassOptions& o) {
  if (t.size() != cIn.size())
    throw std::invalid_argument(fmt::format("first pass: {} times, {} values", t.size(), cIn.size()));
  if (t.size() < 8) throw std::invalid_argument(fmt::format("first pass: {} samples; at least 8", t.size()));
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(cIn[i]))
      throw std::invalid_argument(
          fmt::format("first pass: sample {} is not finite (t = {:g}, c = {:g})", i, t[i], cIn[i]));
    if (i && !(t[i] > t[i - 1]))
      throw std::invalid_argument(fmt::format("first pass: times not increasing at sample {}", i));
  }
  std::vector<double> c(cIn.size());
  for (std::size_t i = 0; i < c.size(); ++i) c[i] = cIn[i] - o.baseline;
  const auto ip = static_cast<std::size_t>(std::max_element(c.begin(), c.end()) - c.begin());
  FirstPass p;
  p.peak = c[ip], p.peakTime = t[ip];
  if (!(p.peak > 0)) throw std::invalid_argument("first pass: the curve never rises above its baseline");
  std::size_t ia = 0;
  while (c[ia] <= o.appearanceFraction * p.peak) ++ia;
  p.appearance = t[ia];
  std::size_t iz = ip;
  while (iz + 1 < c.size() && c[iz] > o.fitFraction * p.peak) ++iz;
  if (c[iz] > o.fitFraction * p.peak || iz - ip < 2) return p;  // not enough of the downslope
  const std::size_t first = ia > 0 ? ia - 1 : 0;

  // t₀ by golden-section search between well before the appearance and just before it.
  const double span = t[ip] - t[first];
  double lo = t[first] - span, hi = t[ia] - 1e-9 * std::max(1.0, std::abs(t[ia]));
  auto sse = [&](double t0) { return fitGivenT0(t, c, first, iz, t0).sse; };
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = hi - g * (hi - lo), b = lo + g * (hi - lo), fa = sse(a), fb = sse(b);
  for (int k = 0; k < 100 && hi - lo > 1e-12 * std::max(1.0, span); ++k) {
    if (fa < fb)
      hi = b, b = a, fb = fa, a = hi - g * (hi - lo), fa = sse(a);
    else
      lo = a, a = b, fa = fb, b = lo + g * (hi - lo), fb = sse(b);
  }
  const Fit f = fitGivenT0(t, c, first, iz, 0.5 * (lo + hi));
  if (!f.ok) return p;
  p.fitted = true;
  p.t0 = f.t0, p.alpha = f.alpha, p.beta = f.beta, p.K = std::exp(f.lnK);
  p.area = p.K * std::pow(p.beta, p.alpha + 1.0) * std::tgamma(p.alpha + 1.0);
  p.meanTransit = p.t0 + (p.alpha + 1.0) * p.beta - o.injectionTime;
  p.fitResidual = std::sqrt(f.sse / double(iz - first + 1)) / p.peak;
  p.fitPeakTime = p.t0 + p.alpha * p.beta;
  p.fitPeak = p.K * std::pow(p.alpha * p.beta, p.alpha) * std::exp(-p.alpha);
  return p;
}

}  // namespace hemoloop::analysis
