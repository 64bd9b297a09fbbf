#include "model/Plausibility.hpp"

#include <cmath>

#include <fmt/format.h>

namespace hemoloop::model {

namespace {

constexpr double kMmHg = 133.322;  // Pa
constexpr double kMl = 1e-6;       // m³
constexpr double kAbsurdFactor = 1e6;

const std::vector<std::pair<const char*, double>> kLengthUnits = {{"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}};
const std::vector<std::pair<const char*, double>> kPressureUnits = {
    {"Pa", 1.0}, {"kPa", 1e3}, {"mmHg", kMmHg}, {"dyn/cm2", 0.1}};

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

std::string unitText(const QuantityRange& q, const std::string& L, const std::string& P) {
  return replaceAll(replaceAll(q.unitPattern, "{L}", L), "{P}", P);
}

double toSI(const QuantityRange& q, double v, double L, double P) {
  return v * std::pow(L, q.lengthPower) * std::pow(P, q.pressurePower);
}

}  // namespace

const std::vector<QuantityRange>& quantityRanges() {
  // Ranges span the human circulation from the largest vessels and chambers down to the
  // smallest 1D arteries the field models, with a margin; the benchmark cases of Boileau et al.
  // 2015 and ADAN56 fall inside them. Sources are textbook values (marked) or the data sets named.
  static const std::vector<QuantityRange> table = {
      {"vessel_length", "vessel length", 1e-3, 3.0, "m", 1, 0, "{L}",
       "shortest segments of ADAN56 (3 mm) to the whole leg; textbook anatomy"},
      {"radius", "vessel radius", 1e-4, 3e-2, "m", 1, 0, "{L}",
       "arterioles of 0.1 mm (the smallest 1D vessels modelled) to the venae cavae (~1.5 cm); textbook anatomy"},
      {"wall_thickness", "wall thickness", 1e-5, 1e-2, "m", 1, 0, "{L}",
       "thin veins (tens of um) to the aortic wall (~2 mm); textbook anatomy"},
      {"young_modulus", "Young's modulus of the wall", 1e4, 1e7, "Pa", 0, 1, "{P}",
       "veins (tens of kPa) to stiff arteries and silicone phantoms (~1 MPa); Boileau et al. 2015 cases 225-700 kPa"},
      {"wave_speed", "reference wave speed", 0.5, 30.0, "m/s", 1, 0, "{L}/s",
       "collapsible veins (~1 m/s) to stiff distal arteries (~10-15 m/s); Mynard & Smolich 2015"},
      {"density", "blood density", 900.0, 1200.0, "kg/m^3", 0, 0, "kg/m^3",
       "whole blood 1040-1070 kg/m^3 (textbook); water-glycerol phantoms", {{"g/cm^3", 1000.0}}},
      {"viscosity", "blood viscosity", 1e-3, 1e-2, "Pa*s", 0, 0, "Pa*s",
       "plasma ~1.2 mPa*s to whole blood at high haematocrit ~8 mPa*s (textbook)", {{"mPa*s (cP)", 1e-3}, {"P (poise)", 0.1}}},
      {"pressure", "pressure", -20 * kMmHg, 300 * kMmHg, "Pa", 0, 1, "{P}",
       "-20 mmHg (veins above the heart) to 300 mmHg (severe hypertension); textbook"},
      {"flow", "flow", -1000 * kMl, 1000 * kMl, "m^3/s", 3, 0, "{L}^3/s",
       "peak aortic flow is 400-800 ml/s; textbook"},
      {"resistance", "resistance", 1e-4 * kMmHg / kMl, 1e4 * kMmHg / kMl, "Pa*s/m^3", -3, 1, "{P}*s/{L}^3",
       "valves (~1e-3 mmHg*s/ml) to the terminal Windkessels of small arteries (~1e3 mmHg*s/ml, ADAN56)"},
      {"compliance", "compliance", 1e-5 * kMl / kMmHg, 100 * kMl / kMmHg, "m^3/Pa", 3, -1, "{L}^3/{P}",
       "small terminal beds (~1e-4 ml/mmHg, ADAN56) to the venous pool (~50 ml/mmHg); textbook"},
      {"inertance", "inertance", 1e-7 * kMmHg / kMl, 1.0 * kMmHg / kMl, "Pa*s^2/m^3", -3, 1, "{P}*s^2/{L}^3",
       "valves and beds: 1e-5 to 0.1 mmHg*s^2/ml in the built-in body's CellML heart (ADAN-86)"},
      {"elastance", "chamber elastance", 1e-3 * kMmHg / kMl, 10 * kMmHg / kMl, "Pa/m^3", -3, 1, "{P}/{L}^3",
       "atria (~0.05 mmHg/ml) to the contracting left ventricle (~2-3 mmHg/ml); textbook and ADAN-86"},
      {"volume", "volume", 0.1 * kMl, 1000 * kMl, "m^3", 3, 0, "{L}^3",
       "chamber volumes 20-200 ml (textbook)"},
      {"valve_bernoulli", "valve Bernoulli coefficient", 1e-8 * kMmHg / (kMl * kMl), 0.1 * kMmHg / (kMl * kMl),
       "Pa*s^2/m^6", -6, 1, "{P}*s^2/{L}^6", "rho/(2 A^2) for orifices of 0.1 to 10 cm^2"},
      {"period", "cardiac period", 0.2, 3.0, "s", 0, 0, "s", "heart rates of 20 to 300 per minute", {{"ms", 1e-3}}},
      {"coupling_step", "coupling time step", 1e-6, 1e-2, "s", 0, 0, "s",
       "the paper's 5e-4 s, within a factor of 20 to 500", {{"ms", 1e-3}}},
      {"grid_spacing", "grid spacing", 1e-4, 5e-2, "m", 1, 0, "{L}",
       "the paper's 1 mm, within a factor of 10 to 50"},
      {"duration", "run duration", 1e-3, 3600.0, "s", 0, 0, "s",
       "one beat to an hour of simulated time", {{"ms", 1e-3}}},
  };
  return table;
}

const QuantityRange* findQuantity(const std::string& name) {
  for (const auto& q : quantityRanges())
    if (name == q.name) return &q;
  return nullptr;
}

std::string fileUnit(const QuantityRange& q, const UnitSystem& u) { return unitText(q, u.lengthName, u.pressureName); }

Plausibility judge(const QuantityRange& q, double v, const UnitSystem& u, const PlausibilityPolicy& policy) {
  Plausibility out;
  const double si = toSI(q, v, u.length, u.pressure);
  const double scale = std::pow(u.length, q.lengthPower) * std::pow(u.pressure, q.pressurePower);
  const std::string unit = fileUnit(q, u);
  double lo = q.lo, hi = q.hi;
  if (const auto it = policy.widened.find(q.name); it != policy.widened.end()) lo = it->second.first, hi = it->second.second;
  auto inRange = [&](double x, double a, double b) { return x >= a && x <= b; };
  // Absurd: beyond 1e6 times the table's range (a model's widening does not move this bound).
  const double absLo = q.lo < 0 ? q.lo * kAbsurdFactor : q.lo / kAbsurdFactor;
  const double absHi = q.hi * kAbsurdFactor;
  const std::string rangeText = fmt::format("{:g} to {:g} {}", lo / scale, hi / scale, unit);
  if (!std::isfinite(si) || (si != 0.0 && !inRange(si, std::min(absLo, lo), std::max(absHi, hi)))) {
    out.verdict = Plausibility::Verdict::Absurd;
    out.message = fmt::format("{:g} {} is not a possible {} (more than {:g} times outside the plausible {})", v, unit,
                              q.description, kAbsurdFactor, rangeText);
  } else if (!policy.off && !inRange(si, lo, hi)) {
    out.verdict = Plausibility::Verdict::Implausible;
    out.message = fmt::format("{:g} {} is outside the plausible range of a {} ({})", v, unit, q.description, rangeText);
  } else {
    return out;
  }
  // The likely unit mistake: another unit of the same dimension that puts the number in range.
  // Of several units that fit, the one that lands nearest the middle of the range (in orders of
  // magnitude): 12.6 given in m fits as cm and as mm, and 12.6 cm is the likelier vessel.
  std::string hint;
  double bestDistance = INFINITY;
  // A signed quantity (pressure, flow) is typically between 1/100 of its upper bound and the bound.
  const double middle = lo > 0 ? std::sqrt(lo * hi) : hi / 10;
  auto consider = [&](double candidateSI, std::string text) {
    if (!inRange(candidateSI, lo, hi) || candidateSI == 0) return;
    const double distance = std::abs(std::log(std::abs(candidateSI) / middle));
    if (distance < bestDistance) bestDistance = distance, hint = std::move(text);
  };
  if (q.lengthPower == 0 && q.pressurePower == 0) {
    for (const auto& [name, f] : q.fixedAlternatives) consider(v * f, fmt::format("{:g} {} (= {:g} {})", v, name, v * f, q.siUnit));
  } else {
    for (const auto& [ln, lf] : kLengthUnits)
      for (const auto& [pn, pf] : kPressureUnits) {
        if ((q.lengthPower == 0 && ln != u.lengthName) || (q.pressurePower == 0 && pn != u.pressureName)) continue;
        if (ln == u.lengthName && pn == u.pressureName) continue;
        consider(toSI(q, v, lf, pf), fmt::format("{:g} {}", v, unitText(q, ln, pn)));
      }
  }
  if (!hint.empty()) {
    out.message += ": did you mean " + hint + "?";
    if (q.lengthPower != 0 && q.pressurePower != 0)
      out.message += fmt::format(" (units.length is {}, units.pressure is {})", u.lengthName, u.pressureName);
    else if (q.lengthPower != 0)
      out.message += fmt::format(" (units.length is {})", u.lengthName);
    else if (q.pressurePower != 0)
      out.message += fmt::format(" (units.pressure is {})", u.pressureName);
    else
      out.message += fmt::format(" (this key is always in {})", q.siUnit);
  }
  return out;
}

}  // namespace hemoloop::model
