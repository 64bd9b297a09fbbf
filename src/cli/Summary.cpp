#include "cli/Summary.hpp"

#include <algorithm>
#include <cmath>

#include "analysis/PulseWave.hpp"
#include "physics/Units.hpp"

namespace hemoloop::cli {

using nlohmann::json;

namespace {
constexpr double kMmHg = physics::kPaPerMmHg, kMl = physics::kM3PerMl;
double maxOf(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }
double minOf(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }
}  // namespace

double cycleMean(const std::vector<double>& y) {
  if (y.size() < 2) return y.empty() ? NAN : y[0];
  double s = 0;
  for (std::size_t k = 0; k < y.size(); ++k) s += (k == 0 || k + 1 == y.size()) ? 0.5 * y[k] : y[k];
  return s / double(y.size() - 1);
}

json periodicSummary(const model::Model& m, const coupling::Simulation::PeriodicReport& rep) {
  const auto& r = rep.last;
  json s;
  s["cycles"] = rep.cycles;
  s["converged"] = rep.converged;
  s["J"] = rep.J;
  s["wall_seconds"] = rep.run.wallSeconds;
  s["wall_seconds_per_cycle"] = rep.cycles ? rep.run.wallSeconds / rep.cycles : 0.0;
  json vessels = json::object();
  for (std::size_t v = 0; v < m.vessels.size() && v < r.P.size(); ++v) {
    const auto& P = r.P[v][1];
    const auto& Q = r.Q[v][1];
    vessels[m.vessels[v].id] = {{"name", m.vessels[v].name},
                                {"Q_mean_ml_s", cycleMean(Q) / kMl}, {"Q_max_ml_s", maxOf(Q) / kMl}, {"Q_min_ml_s", minOf(Q) / kMl},
                                {"P_mean_mmHg", cycleMean(P) / kMmHg}, {"P_max_mmHg", maxOf(P) / kMmHg},
                                {"P_min_mmHg", minOf(P) / kMmHg}};
  }
  s["vessels"] = vessels;
  json beds = json::object();
  for (std::size_t b = 0; b < m.beds.size() && b < r.bedQ.size(); ++b)
    beds[m.beds[b].id] = {{"name", m.beds[b].name}, {"Q_mean_ml_s", cycleMean(r.bedQ[b][0]) / kMl},
                          {"P_arterioles_mean_mmHg", cycleMean(r.bedP[b][0]) / kMmHg},
                          {"P_venules_mean_mmHg", cycleMean(r.bedP[b][2]) / kMmHg}};
  s["beds"] = beds;
  if (r.hasHeart && m.heart && m.run.period) {
    const char* names[4] = {"ra", "rv", "la", "lv"};
    json heart = json::object();
    for (int c = 0; c < 4; ++c)
      heart[names[c]] = {{"P_max_mmHg", maxOf(r.chamberP[c]) / kMmHg}, {"P_min_mmHg", minOf(r.chamberP[c]) / kMmHg},
                         {"P_mean_mmHg", cycleMean(r.chamberP[c]) / kMmHg},
                         {"V_max_ml", maxOf(r.chamberV[c]) / kMl}, {"V_min_ml", minOf(r.chamberV[c]) / kMl}};
    s["heart"] = heart;
    const double T = *m.run.period;
    const double qav = cycleMean(r.valveQ[3]);  // aortic valve
    s["cardiac_output_l_min"] = qav * 60.0 / 1e-3;
    s["stroke_volume_ml"] = qav * T / kMl;
    // Pulse wave transit from the aortic root (foot to foot) to every artery's midpoint.
    std::vector<double> L;
    for (const auto& v : m.vessels) L.push_back(v.length);
    std::vector<analysis::ArterialGraphEdge> edges;
    for (const auto& j : m.junctions)
      for (const auto& a : j.ends)
        for (const auto& b : j.ends)
          if (a.end == model::End::Outlet && b.end == model::End::Inlet && m.vessels[a.vessel].lawName == "artery" &&
              m.vessels[b.vessel].lawName == "artery")
            edges.push_back({a.vessel, b.vessel});
    const int root = m.heart->aorta;
    const auto dist = analysis::midpointDistances(root, L, edges);
    const double foot0 = analysis::footTime(r.t, r.P[root][0]);
    double pwttMax = 0, pwvSum = 0;
    int n = 0;
    json sites = json::object();
    for (std::size_t v = 0; v < m.vessels.size(); ++v) {
      if (static_cast<int>(v) == root || !std::isfinite(dist[v])) continue;
      double pwtt = analysis::footTime(r.t, r.P[v][1]) - foot0;
      if (!std::isfinite(pwtt)) continue;
      if (pwtt < 0) pwtt += T;
      if (pwtt <= 0) continue;
      pwttMax = std::max(pwttMax, pwtt);
      pwvSum += dist[v] / pwtt;
      ++n;
      sites[m.vessels[v].id] = {{"distance_cm", dist[v] * 100}, {"pwtt_s", pwtt}, {"pwv_cm_s", dist[v] / pwtt * 100}};
    }
    s["pwtt_max_s"] = pwttMax;
    s["pwv_mean_cm_s"] = n ? pwvSum / n * 100 : 0.0;
    s["pulse_wave"] = sites;
  }
  return s;
}

}  // namespace hemoloop::cli
