#include "cli/TransportRun.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "analysis/IndicatorDilution.hpp"

namespace hemoloop::cli {

using nlohmann::json;

TransportRun::TransportRun(const model::Model& m, coupling::Simulation& sim, const io::OutputDir& dir,
                           double transportDx)
    : m_(m), transportDx_(transportDx), dir_(dir) {
  tr_ = std::make_unique<coupling::CirculationTransport>(m, sim.network(), int(m.solutes.size()), transportDx);
  tr_->applySolutes(m);
  // Sites: the heart's chambers, the pulmonary compartments, the aortic root and every vessel's
  // midpoint (the whole body's 321 probes at every output interval would be ~30 MB a solute).
  static const char* chambers[4] = {"ra", "rv", "la", "lv"};
  for (int c = 0; c < 4; ++c) {
    sites_.push_back(chambers[c]);
    nodes_.push_back(tr_->chamberNode(c));
  }
  for (std::size_t k = 0; k < m.heart->compartments.size(); ++k) {
    sites_.push_back(m.heart->compartments[k].id);
    nodes_.push_back(tr_->pulmonaryNode(k));
  }
  sites_.push_back("aortic_root");
  nodes_.push_back(tr_->vesselNode(m.heart->aorta, 0));
  for (std::size_t v = 0; v < m.vessels.size(); ++v) {
    sites_.push_back(m.vessels[v].id + "_mid");
    nodes_.push_back(tr_->vesselNodeAt(int(v), 0.5 * m.vessels[v].length));
  }
  std::vector<std::string> ids;
  for (const auto& s : m.solutes) ids.push_back(s.id);
  csv_ = std::make_unique<io::SoluteCsvWriter>(dir, "solutes.csv", sites_, ids);
  series_.assign(sites_.size(), std::vector<std::vector<double>>(ids.size()));
  now_.assign(sites_.size(), std::vector<double>(ids.size(), 0.0));
  for (std::size_t v = 0; v < m.vessels.size(); ++v) {
    const double L = m.vessels[v].length;
    vesselSites_.push_back(
        {tr_->vesselNodeAt(int(v), 0), tr_->vesselNodeAt(int(v), 0.5 * L), tr_->vesselNodeAt(int(v), L)});
  }
  for (std::size_t b = 0; b < m.beds.size(); ++b)
    bedSites_.push_back({tr_->bedNode(int(b), 0), tr_->bedNode(int(b), 1), tr_->bedNode(int(b), 2)});
  for (int c = 0; c < 4; ++c) chamberSites_.push_back(tr_->chamberNode(c));
  for (std::size_t k = 0; k < m.heart->compartments.size(); ++k) pulmonarySites_.push_back(tr_->pulmonaryNode(k));
  for (const auto& s : m.solutes) {
    io::SoluteSeries x;
    x.id = s.id, x.unit = s.unit;
    x.vessels.resize(vesselSites_.size());
    x.beds.resize(bedSites_.size());
    x.chambers.resize(chamberSites_.size());
    x.pulmonary.resize(pulmonarySites_.size());
    results_.solutes.push_back(std::move(x));
  }
  sim.attachTransport(tr_.get());
  // The coupled run's samples come through here; the replay's through sample() alone.
  tr_->sampleEvery(interval(m), sim.network().time(), [this](double t) {
    sample(t);
    results_.coupledSamples = results_.t.size();
  });
  if (m.run.period) {
    const double T = *m.run.period;
    const int faces = tr_->graph().faces();
    tr_->onInterval([this, T, faces](double ta, double dt, const std::vector<double>& F) {
      const long long c = (long long)std::floor(ta / T + 1e-9);
      if (c != curCycle_) {
        if (cur_ && curCycle_ >= 0) last_ = std::move(cur_);  // the cycle just completed
        cur_ = std::make_unique<transport::PeriodicFlow>(faces, kReplaySteps, T);
        curCycle_ = c;
      }
      const double x = (ta + 0.5 * dt - double(c) * T) / T * kReplaySteps;  // the interval's middle
      cur_->add(std::clamp(int(std::floor(x)), 0, kReplaySteps - 1), F);
    });
  }
}

void TransportRun::sample(double t) {
  const auto& g = tr_->graph();
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    for (std::size_t s = 0; s < now_[i].size(); ++s) {
      now_[i][s] = g.concentration(int(s), nodes_[i]) / m_.solutes[s].plasmaFraction;
      series_[i][s].push_back(now_[i][s]);
    }
  t_.push_back(t);
  csv_->sample(t, now_);
  for (std::size_t s = 0; s < results_.solutes.size(); ++s) {
    auto& x = results_.solutes[s];
    const double f = m_.solutes[s].plasmaFraction;  // insulin: per volume of plasma
    const auto c = [&](int node) { return g.concentration(int(s), node) / f; };
    for (std::size_t v = 0; v < vesselSites_.size(); ++v)
      for (int k = 0; k < 3; ++k) x.vessels[v][k].push_back(c(vesselSites_[v][k]));
    for (std::size_t b = 0; b < bedSites_.size(); ++b)
      for (int k = 0; k < 3; ++k) x.beds[b][k].push_back(c(bedSites_[b][k]));
    for (std::size_t i = 0; i < chamberSites_.size(); ++i) x.chambers[i].push_back(c(chamberSites_[i]));
    for (std::size_t i = 0; i < pulmonarySites_.size(); ++i) x.pulmonary[i].push_back(c(pulmonarySites_[i]));
  }
  results_.t.push_back(t);
}

void TransportRun::replay(double seconds, const std::function<void(double, double)>& progress) {
  if (!m_.run.period) throw std::runtime_error("the long-time mode needs a periodic run (run.period_s)");
  // The run ended at a cycle boundary: the cycle recorded last is complete.
  if (cur_ && tr_->substeps() > 0) last_ = std::move(cur_);
  if (!last_)
    throw std::runtime_error("the long-time mode needs one whole cycle of the periodic flow, and the run has none");
  const auto wall0 = std::chrono::steady_clock::now();
  auto& g = tr_->graph();
  *last_ = last_->merged(kReplaySteps / kReplayMacroSteps);
  const double imbalance = last_->balanceMixingPoints(g);
  const double correction = last_->closeCycle(g);
  // Sampled as the computed cycles were, but at most ~4000 times (an hour every 0.9 s).
  const double h = last_->dt(), every = std::max(interval(m_), seconds / 4000.0);
  const double t0 = t_.empty() ? 0.0 : t_.back();
  const long long steps = std::llround(seconds / h);
  // The organ model on the merged, closed cycle (its mean bed flows), acting after every step.
  if (m_.metabolism) metabolism_ = std::make_unique<MetabolismRun>(m_, *tr_, *last_, g);
  long long n = 0;
  auto lastProgress = wall0;
  const long long sub = last_->replay(g, t0, double(steps) * h, [&](double tb) {
    const double ta = tb - h;
    if (metabolism_) metabolism_->advance(g, tb - t0, h);
    if (std::floor(tb / every + 1e-9) > std::floor(ta / every + 1e-9)) sample(tb);
    ++n;
    const auto now = std::chrono::steady_clock::now();
    if (progress && (now - lastProgress > std::chrono::seconds(1) || n == steps)) {
      progress(double(n) * h, double(steps) * h);
      lastProgress = now;
    }
  });
  longTime_ = {{"duration_s", double(steps) * h},
               {"step_s", h},
               {"solutes_csv_interval_s", every},
               {"transport_steps", sub},
               {"cycle_closure_largest_relative", correction},
               {"mixing_imbalance_largest_relative", imbalance},
               {"wall_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count()}};
}

TransportRun::~TransportRun() = default;

double TransportRun::interval(const model::Model& m) { return std::max(m.run.outputInterval, 0.01); }

void TransportRun::close() {
  if (csv_) csv_->close();
  if (metabolism_) metabolism_->write(dir_);
}

namespace {
/// ∫t r dt / ∫r dt of a piecewise-linear rate table: where a bolus of that shape is centred.
double tableCentroid(const model::SoluteSpec::Source& src) {
  const auto& t = src.tableTime;
  const auto& r = src.tableRate;
  double m0 = 0, m1 = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double h = t[i] - t[i - 1];
    m0 += 0.5 * h * (r[i - 1] + r[i]);
    // ∫ t r(t) over a linear piece: h/6 · (r0 (2 t0 + t1) + r1 (t0 + 2 t1)).
    m1 += h / 6.0 * (r[i - 1] * (2 * t[i - 1] + t[i]) + r[i] * (t[i - 1] + 2 * t[i]));
  }
  return m0 > 0 ? m1 / m0 : t.front();
}
}  // namespace

json TransportRun::summary(const coupling::Network& net) const {
  json out = {{"control_volumes", tr_->controlVolumes()},
              {"transport_steps", tr_->substeps()},
              {"cell_volume_drift", tr_->volumeDrift(net)},
              {"transport_dx_m", transportDx_ > 0 ? json(transportDx_) : json("the flow grid")},
              {"solutes_csv_interval_s", interval(m_)},
              {"mass_balance_note",
               "final = initial + added - removed + clipped + volume_imbalance; volume_imbalance is what the flow "
               "solver's own non-conservation at the 1D vessel ends made or destroyed (docs/transport.md)"},
              {"solutes_csv",
               "probe,t_s,solute,c over the whole run: the chambers ra, rv, la, lv, the pulmonary "
               "compartments, aortic_root (the aorta's inlet) and <vessel>_mid"},
              {"results_h5",
               "solutes/<id>/vessels [vessel][inlet, midpoint, outlet][sample], beds [bed][compartment][sample], "
               "chambers [4][sample], pulmonary [compartment][sample] at solutes/time_s (the same samples as "
               "solutes.csv), in a periodic run's results.h5"},
              {"samples", results_.t.size()},
              {"coupled_samples", results_.coupledSamples}};
  json solutes = json::object();
  const auto& g = tr_->graph();
  for (std::size_t s = 0; s < m_.solutes.size(); ++s) {
    const auto& spec = m_.solutes[s];
    const auto b = g.balance(int(s));
    const double k = 1.0 / spec.volumeUnit;  // concentration unit · m³ → amount
    json j = {{"unit", spec.unit},
              {"mass_balance",
               {{"unit", spec.unit.find('/') != std::string::npos ? spec.amountUnit : spec.unit + "·L"},
                {"initial", b.initial * k},
                {"added", b.added * k},
                {"removed", b.removed * k},
                {"clipped", b.clipped * k},
                {"volume_imbalance", b.imbalance * k},
                {"final", b.current * k},
                {"relative_error", b.relativeError()}}}};
    // Where it enters, as the model file names the sites (the report plots the injection site).
    json sources = json::array();
    for (const auto& src : spec.sources) {
      static const char* kinds[4] = {"vessel", "bed", "chamber", "pulmonary"};
      static const char* comps[3] = {"arterioles", "capillaries", "venules"};
      json site = {{kinds[int(src.site.kind)], src.site.id}};
      if (src.site.kind == model::SoluteSite::Kind::Vessel) site["position"] = src.site.position;
      if (src.site.kind == model::SoluteSite::Kind::Bed) site["compartment"] = comps[src.site.compartment];
      json o = {{"site", site}, {"where", src.site.describe()}};
      if (src.tableTime.empty()) {
        o.update({{"rate", src.rate}, {"start_s", src.start}});
        if (std::isfinite(src.duration)) o["duration_s"] = src.duration;
      } else {
        o["rate_table"] = {{"t_s", src.tableTime}, {"values", src.tableRate}};
      }
      sources.push_back(o);
    }
    j["sources"] = sources;
    // First pass at each site, timed from the middle of the solute's first timed source (a
    // table's: its rate-weighted mean time).
    double tInj = 0, dose = 0;
    for (const auto& src : spec.sources)
      if (!src.tableTime.empty() || std::isfinite(src.duration)) {
        tInj = src.tableTime.empty() ? src.start + 0.5 * src.duration : tableCentroid(src);
        dose = b.added * k;  // what the timed source delivered (on whole steps)
        break;
      }
    json sites = json::object();
    for (std::size_t i = 0; i < sites_.size(); ++i) {
      const auto& c = series_[i][s];
      if (c.size() < 8) continue;
      analysis::FirstPassOptions o;
      o.injectionTime = tInj;
      o.baseline = c.front();
      try {
        const auto fp = analysis::firstPass(t_, c, o);
        sites[sites_[i]] = {{"appearance_s", fp.appearance},
                            {"peak_s", fp.peakTime},
                            {"peak_c", fp.peak + o.baseline},
                            {"fitted", fp.fitted}};
        if (fp.fitted) {
          sites[sites_[i]].update({{"mean_transit_s", fp.meanTransit},
                                   {"first_pass_area", fp.area},
                                   {"fit_peak_s", fp.fitPeakTime},
                                   {"fit_peak_c", fp.fitPeak + o.baseline}});
          // Stewart–Hamilton: the flow that carried the whole dose past this site, dose / area
          // (the cardiac output where all of it passes: aortic root, pulmonary artery).
          if (dose > 0 && fp.area > 0 && spec.unit.find('/') != std::string::npos)
            sites[sites_[i]]["stewart_hamilton_l_min"] = dose / fp.area * spec.volumeUnit * 6e4;
        }
      } catch (const std::invalid_argument& e) {
        sites[sites_[i]] = {{"first_pass", std::string("none: ") + e.what()}};
      }
    }
    j["sites"] = sites;
    // Where the run ended, in the chambers and every bed's compartments (blood age: the mean age there).
    json beds = json::object();
    for (std::size_t b = 0; b < m_.beds.size(); ++b)
      beds[m_.beds[b].id] = {{"arterioles", g.concentration(int(s), tr_->bedNode(int(b), 0))},
                             {"capillaries", g.concentration(int(s), tr_->bedNode(int(b), 1))},
                             {"venules", g.concentration(int(s), tr_->bedNode(int(b), 2))}};
    json chambers = json::object();
    static const char* names[4] = {"ra", "rv", "la", "lv"};
    for (int c = 0; c < 4; ++c) chambers[names[c]] = g.concentration(int(s), tr_->chamberNode(c));
    j["end_concentration"] = {{"chambers", chambers}, {"beds", beds}};
    solutes[spec.id] = j;
  }
  out["solutes"] = solutes;
  if (!longTime_.is_null()) out["long_time"] = longTime_;
  if (metabolism_) out["metabolism"] = metabolism_->summary(g);
  return out;
}

}  // namespace hemoloop::cli
