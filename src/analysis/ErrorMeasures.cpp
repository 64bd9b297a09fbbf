#include "analysis/ErrorMeasures.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hemoloop::analysis {

double interpolate(const std::vector<double>& t, const std::vector<double>& y, double tq) {
  if (t.empty()) throw std::invalid_argument("interpolate: empty series");
  if (tq <= t.front()) return y.front();
  if (tq >= t.back()) return y.back();
  const auto it = std::upper_bound(t.begin(), t.end(), tq);
  const std::size_t i = static_cast<std::size_t>(it - t.begin());
  const double th = (tq - t[i - 1]) / (t[i] - t[i - 1]);
  return y[i - 1] + th * (y[i] - y[i - 1]);
}

ErrorMeasures compareSignals(const std::vector<double>& ts, const std::vector<double>& ys,
                             const std::vector<double>& tr, const std::vector<double>& yr, Normalisation n) {
  if (tr.empty() || tr.size() != yr.size() || ts.size() != ys.size() || ts.empty())
    throw std::invalid_argument("compareSignals: empty or mismatched series");
  double maxAbs = 0, smax = -INFINITY, smin = INFINITY, rmax = -INFINITY, rmin = INFINITY;
  for (double r : yr) maxAbs = std::max(maxAbs, std::abs(r)), rmax = std::max(rmax, r), rmin = std::min(rmin, r);
  ErrorMeasures e;
  double sum = 0;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    const double s = interpolate(ts, ys, tr[k]);
    smax = std::max(smax, s), smin = std::min(smin, s);
    const double d = (s - yr[k]) / (n == Normalisation::PointByPoint ? yr[k] : maxAbs);
    sum += d * d;
    e.max = std::max(e.max, std::abs(d));
  }
  e.rms = std::sqrt(sum / double(tr.size()));
  const double nsys = n == Normalisation::PointByPoint ? rmax : maxAbs;
  const double ndia = n == Normalisation::PointByPoint ? rmin : maxAbs;
  e.sys = std::abs(smax - rmax) / std::abs(nsys);
  e.dias = std::abs(smin - rmin) / std::abs(ndia);
  return e;
}

}  // namespace hemoloop::analysis
