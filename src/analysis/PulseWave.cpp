#include "analysis/PulseWave.hpp"

#include <algorithm>
#include <cmath>
#include <queue>

namespace hemoloop::analysis {

double footTime(const std::vector<double>& t, const std::vector<double>& P) {
  if (t.size() < 3) return NAN;
  const auto mn = std::min_element(P.begin(), P.end());
  const auto mx = std::max_element(P.begin(), P.end());
  if (*mx - *mn <= 1e-9 * std::abs(*mx)) return NAN;
  // Steepest rise in the cycle (periodic wrap-around included).
  const std::size_t n = P.size();
  std::size_t k = 0;
  double best = -INFINITY;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double s = (P[i + 1] - P[i]) / (t[i + 1] - t[i]);
    if (s > best) best = s, k = i;
  }
  const double tm = 0.5 * (t[k] + t[k + 1]), pm = 0.5 * (P[k] + P[k + 1]);
  // The minimum before the upstroke: search backwards (cyclically) from k for the trough.
  double trough = P[k];
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = (k + n - j) % n;
    if (P[i] <= trough) trough = P[i];
    else if (P[i] > trough + 0.02 * (*mx - *mn)) break;  // climbed out of the trough
  }
  return tm - (pm - trough) / best;
}

std::vector<double> midpointDistances(int root, const std::vector<double>& L, const std::vector<ArterialGraphEdge>& edges) {
  // Dijkstra on vessels, weight = distance from the root inlet to each vessel's inlet.
  std::vector<double> toInlet(L.size(), INFINITY);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  toInlet[root] = 0;
  q.push({0, root});
  while (!q.empty()) {
    const auto [d, v] = q.top();
    q.pop();
    if (d > toInlet[v]) continue;
    for (const auto& e : edges) {
      if (e.parentVessel != v) continue;
      const double nd = d + L[v];
      if (nd < toInlet[e.childVessel]) toInlet[e.childVessel] = nd, q.push({nd, e.childVessel});
    }
  }
  std::vector<double> mid(L.size(), NAN);
  for (std::size_t v = 0; v < L.size(); ++v)
    if (std::isfinite(toInlet[v])) mid[v] = toInlet[v] + 0.5 * L[v];
  return mid;
}

}  // namespace hemoloop::analysis
