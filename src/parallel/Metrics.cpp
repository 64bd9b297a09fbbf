#include "parallel/Metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace hemoloop::parallel {

namespace {

double meanOf(std::span<const double> t) {
  if (t.empty()) throw std::invalid_argument("load balance of no workers");
  for (double x : t)
    if (!std::isfinite(x) || x < 0) throw std::invalid_argument("busy times must be finite and >= 0");
  return std::accumulate(t.begin(), t.end(), 0.0) / static_cast<double>(t.size());
}

void checkMakespan(double t) {
  if (!std::isfinite(t) || t <= 0) throw std::invalid_argument("makespans must be finite and > 0");
}

}  // namespace

double cLoss(std::span<const double> busySeconds) {
  const double mean = meanOf(busySeconds);
  const double max = *std::max_element(busySeconds.begin(), busySeconds.end());
  return max > 0 ? (1.0 - mean / max) * 100.0 : 0.0;
}

double cVar(std::span<const double> busySeconds) {
  const double mean = meanOf(busySeconds);
  if (mean <= 0) return 0.0;
  double sum = 0;
  for (double t : busySeconds) {
    const double r = (t - mean) / mean;
    sum += r * r;
  }
  return std::sqrt(sum / static_cast<double>(busySeconds.size())) * 100.0;
}

double speedup(double makespan1, double makespanP) {
  checkMakespan(makespan1);
  checkMakespan(makespanP);
  return makespan1 / makespanP;
}

double efficiency(double makespan1, double makespanP, int p) {
  if (p < 1) throw std::invalid_argument("efficiency: p must be at least 1");
  return speedup(makespan1, makespanP) / p;
}

}  // namespace hemoloop::parallel
