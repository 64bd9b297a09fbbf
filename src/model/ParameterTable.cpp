#include "model/ParameterTable.hpp"

#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "model/Plausibility.hpp"
#include "physics/Units.hpp"

namespace hemoloop::model {

namespace {

constexpr double kMmHg = physics::kPaPerMmHg;
constexpr double kMl = physics::kM3PerMl;

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

}  // namespace

const UnitKindInfo& unitKindInfo(UnitKind k) {
  static const std::vector<UnitKindInfo> table = {
      {UnitKind::None, 0, 0, "", "", "dimensionless"},
      {UnitKind::Length, 1, 0, "{L}", "m", "length unit of the units block: m, cm or mm"},
      {UnitKind::Pressure, 0, 1, "{P}", "Pa", "pressure unit of the units block: Pa, kPa, mmHg or dyn/cm2"},
      {UnitKind::Speed, 1, 0, "{L}/s", "m/s", "length/s, e.g. cm/s with cm"},
      {UnitKind::Flow, 3, 0, "{L}^3/s", "m^3/s", "length^3/s, e.g. ml/s with cm"},
      {UnitKind::Volume, 3, 0, "{L}^3", "m^3", "length^3, e.g. ml with cm"},
      {UnitKind::Resistance, -3, 1, "{P}*s/{L}^3", "Pa*s/m^3", "pressure*s/length^3, e.g. mmHg*s/ml"},
      {UnitKind::Inertance, -3, 1, "{P}*s^2/{L}^3", "Pa*s^2/m^3", "pressure*s^2/length^3, e.g. mmHg*s^2/ml"},
      {UnitKind::Compliance, 3, -1, "{L}^3/{P}", "m^3/Pa", "length^3/pressure, e.g. ml/mmHg"},
      {UnitKind::Elastance, -3, 1, "{P}/{L}^3", "Pa/m^3", "pressure/length^3, e.g. mmHg/ml"},
      {UnitKind::Bernoulli, -6, 1, "{P}*s^2/{L}^6", "Pa*s^2/m^6", "pressure*s^2/length^6, e.g. mmHg*s^2/ml^2"},
      {UnitKind::Seconds, 0, 0, "s", "s", "s, always SI"},
      {UnitKind::Density, 0, 0, "kg/m^3", "kg/m^3", "kg/m^3, always SI"},
      {UnitKind::Viscosity, 0, 0, "Pa*s", "Pa*s", "Pa*s, always SI"},
  };
  for (const auto& i : table)
    if (i.kind == k) return i;
  throw std::logic_error("unitKindInfo: a unit kind without an entry");
}

std::string unitText(UnitKind k, const std::string& L, const std::string& P) {
  return replaceAll(replaceAll(unitKindInfo(k).pattern, "{L}", L), "{P}", P);
}

bool Bounds::contains(double x) const {
  if (loOpen ? !(x > lo) : !(x >= lo)) return false;
  if (hiOpen ? !(x < hi) : !(x <= hi)) return false;
  return true;
}

std::string Bounds::text() const {
  if (lo == 0.0 && loOpen && std::isinf(hi)) return "> 0";
  if (lo == 0.0 && !loOpen && std::isinf(hi)) return ">= 0";
  if (std::isinf(lo) && std::isinf(hi)) return "a finite number";
  return fmt::format("in {}{:g}, {:g}{}", loOpen ? "(" : "[", lo, hi, hiOpen ? ")" : "]");
}

const Parameter& ElementKind::operator[](const std::string& key) const {
  for (const auto& p : parameters)
    if (key == p.key) return p;
  throw std::logic_error(fmt::format("parameter table '{}' has no key '{}'", name, key));
}

// ---------------------------------------------------------------------------------------------
// The quantity table (Plausibility.hpp): plausible ranges, SI, with their sources.

namespace {

/// A row of the quantity table, its unit written as a unit kind (the table's powers and pattern).
QuantityRange quantity(const char* name, const char* description, double lo, double hi, UnitKind unit,
                       const char* source, std::vector<std::pair<const char*, double>> fixedAlternatives = {}) {
  const UnitKindInfo& u = unitKindInfo(unit);
  return {name,          description,     lo,        hi,     u.siUnit,
          u.lengthPower, u.pressurePower, u.pattern, source, std::move(fixedAlternatives)};
}

}  // namespace

UnitKind unitKindOf(const QuantityRange& q) {
  for (UnitKind k :
       {UnitKind::None, UnitKind::Length, UnitKind::Pressure, UnitKind::Speed, UnitKind::Flow, UnitKind::Volume,
        UnitKind::Resistance, UnitKind::Inertance, UnitKind::Compliance, UnitKind::Elastance, UnitKind::Bernoulli,
        UnitKind::Seconds, UnitKind::Density, UnitKind::Viscosity})
    if (std::string(unitKindInfo(k).pattern) == q.unitPattern) return k;
  throw std::logic_error(std::string("quantity ") + q.name + ": a unit of no unit kind");
}

const char* quantityOtherUses(const std::string& name) {
  static const std::map<std::string, const char*> uses = {{"pressure", "pressure waveforms"},
                                                          {"flow", "flow waveforms"},
                                                          {"grid_spacing", "`--dx`"},
                                                          {"duration", "`--duration`"}};
  const auto it = uses.find(name);
  return it == uses.end() ? "" : it->second;
}

const std::vector<QuantityRange>& quantityRanges() {
  // Ranges span the human circulation from the largest vessels and chambers down to the
  // smallest 1D arteries the field models, with a margin; the benchmark cases of Boileau et al.
  // 2015 and ADAN56 fall inside them. Sources are textbook values (marked) or the data sets named.
  using U = UnitKind;
  static const std::vector<QuantityRange> table = {
      quantity("vessel_length", "vessel length", 1e-3, 3.0, U::Length,
               "shortest segments of ADAN56 (3 mm) to the whole leg; textbook anatomy"),
      quantity(
          "radius", "vessel radius", 1e-4, 3e-2, U::Length,
          "arterioles of 0.1 mm (the smallest 1D vessels modelled) to the venae cavae (~1.5 cm); textbook anatomy"),
      quantity("wall_thickness", "wall thickness", 1e-5, 1e-2, U::Length,
               "thin veins (tens of um) to the aortic wall (~2 mm); textbook anatomy"),
      quantity("young_modulus", "Young's modulus of the wall", 1e4, 1e7, U::Pressure,
               "veins (tens of kPa) to stiff arteries and silicone phantoms (~1 MPa); Boileau et al. 2015 cases "
               "225-700 kPa"),
      quantity("wave_speed", "reference wave speed", 0.5, 30.0, U::Speed,
               "collapsible veins (~1 m/s) to stiff distal arteries (~10-15 m/s); Mynard & Smolich 2015"),
      quantity("density", "blood density", 900.0, 1200.0, U::Density,
               "whole blood 1040-1070 kg/m^3 (textbook); water-glycerol phantoms", {{"g/cm^3", 1000.0}}),
      quantity("viscosity", "blood viscosity", 1e-3, 1e-2, U::Viscosity,
               "plasma ~1.2 mPa*s to whole blood at high haematocrit ~8 mPa*s (textbook)",
               {{"mPa*s (cP)", 1e-3}, {"P (poise)", 0.1}}),
      quantity("pressure", "pressure", -20 * kMmHg, 300 * kMmHg, U::Pressure,
               "-20 mmHg (veins above the heart) to 300 mmHg (severe hypertension); textbook"),
      quantity("flow", "flow", -1000 * kMl, 1000 * kMl, U::Flow, "peak aortic flow is 400-800 ml/s; textbook"),
      quantity("resistance", "resistance", 1e-4 * kMmHg / kMl, 1e4 * kMmHg / kMl, U::Resistance,
               "valves (~1e-3 mmHg*s/ml) to the terminal Windkessels of small arteries (~1e3 mmHg*s/ml, ADAN56)"),
      quantity("compliance", "compliance", 1e-5 * kMl / kMmHg, 100 * kMl / kMmHg, U::Compliance,
               "small terminal beds (~1e-4 ml/mmHg, ADAN56) to the venous pool (~50 ml/mmHg); textbook"),
      quantity("inertance", "inertance", 1e-7 * kMmHg / kMl, 1.0 * kMmHg / kMl, U::Inertance,
               "valves and beds: 1e-5 to 0.1 mmHg*s^2/ml in the built-in body's CellML heart (ADAN-86)"),
      quantity("elastance", "chamber elastance", 1e-3 * kMmHg / kMl, 10 * kMmHg / kMl, U::Elastance,
               "atria (~0.05 mmHg/ml) to the contracting left ventricle (~2-3 mmHg/ml); textbook and ADAN-86"),
      quantity("volume", "volume", 0.1 * kMl, 1000 * kMl, U::Volume, "chamber volumes 20-200 ml (textbook)"),
      quantity("unstressed_volume", "unstressed volume", 1e-3 * kMl, 4000 * kMl, U::Volume,
               "a 5 l blood volume, 64 % of it in the systemic veins (Guyton & Hall, textbook): a few litres in all; "
               "the smallest beds of a 27-bed body hold under 1 ml"),
      quantity("valve_bernoulli", "valve Bernoulli coefficient", 1e-8 * kMmHg / (kMl * kMl), 0.1 * kMmHg / (kMl * kMl),
               U::Bernoulli, "rho/(2 A^2) for orifices of 0.1 to 10 cm^2"),
      quantity("period", "cardiac period", 0.2, 3.0, U::Seconds, "heart rates of 20 to 300 per minute", {{"ms", 1e-3}}),
      quantity("coupling_step", "coupling time step", 1e-6, 1e-2, U::Seconds,
               "the paper's 5e-4 s, within a factor of 20 to 500", {{"ms", 1e-3}}),
      quantity("grid_spacing", "grid spacing", 1e-4, 5e-2, U::Length, "the paper's 1 mm, within a factor of 10 to 50"),
      quantity("duration", "run duration", 1e-3, 3600.0, U::Seconds, "one beat to an hour of simulated time",
               {{"ms", 1e-3}}),
  };
  return table;
}

// ---------------------------------------------------------------------------------------------
// The element tables.

namespace {

using U = UnitKind;
using T = ParamType;
constexpr Need kReq = Need::Required, kOpt = Need::Optional, kAlt = Need::Alternative;
const Bounds kAny = Bounds::any(), kPos = Bounds::positive(), kNonNeg = Bounds::nonNegative();
const Bounds kFraction{0.0, 1.0, false, false};
constexpr std::nullopt_t kNoDefault = std::nullopt;

Parameter number(const char* key, U unit, Need need, Bounds b, std::optional<double> def, const char* defText,
                 const char* quantity, const char* description) {
  return {key, T::Number, unit, need, b, def, defText, quantity, description};
}
Parameter integer(const char* key, Need need, int lo, int hi, std::optional<double> def, const char* description) {
  return {key, T::Integer, U::None, need, {double(lo), double(hi), false, false}, def, "", nullptr, description};
}
Parameter choice(const char* key, Need need, std::vector<const char*> options, const char* defText,
                 const char* description) {
  Parameter p{key, T::Enum, U::None, need, kAny, kNoDefault, defText, nullptr, description};
  p.options = std::move(options);
  return p;
}
Parameter boolean(const char* key, const char* defText, const char* description) {
  return {key, T::Boolean, U::None, kOpt, kAny, kNoDefault, defText, nullptr, description};
}
Parameter id(const char* key, Need need, const char* description) {
  return {key, T::Id, U::None, need, kAny, kNoDefault, "", nullptr, description};
}
Parameter text(const char* key, Need need, const char* defText, const char* description) {
  return {key, T::Text, U::None, need, kAny, kNoDefault, defText, nullptr, description};
}
Parameter other(const char* key, Need need, const char* schemaRef, const char* description) {
  Parameter p{key, T::Other, U::None, need, kAny, kNoDefault, "", nullptr, description};
  p.schemaRef = schemaRef;
  return p;
}

std::vector<ElementKind> makeTables() {
  std::vector<ElementKind> t;
  {
    Parameter viscosity = number("viscosity_Pa_s", U::Viscosity, kOpt, kNonNeg, 0.0045, "", "viscosity",
                                 "Dynamic viscosity mu (0 makes an inviscid model, judged implausible)");
    viscosity.judgeZero = true;
    t.push_back({"blood",
                 "/blood",
                 "Blood properties, always SI whatever the units block says.",
                 {number("density_kg_m3", U::Density, kOpt, kPos, 1050.0, "", "density", "Density rho"), viscosity}});
  }
  t.push_back(
      {"numerics",
       "/numerics",
       "Discretisation and coupling settings.",
       {number("dx", U::Length, kOpt, kPos, 1e-3, "", "grid_spacing",
               "Target cell size; must not exceed any vessel length"),
        integer("min_cells", kOpt, 2, 1000000, 10, "Minimum number of cells per vessel"),
        number("cfl", U::None, kOpt, {0.0, 1.0, true, false}, 0.9, "", nullptr, "Courant number of the automatic step"),
        number("coupling_dt_s", U::Seconds, kOpt, kPos, 5e-4, "", "coupling_step",
               "Coupling (and sampling) time step Delta t_c"),
        number("time_step_s", U::Seconds, kOpt, kPos, kNoDefault, "the stable step", nullptr,
               "Forced solver time step; must divide coupling_dt_s and is refused above the stable limit"),
        choice("junction_pressure", kOpt, {"total", "static", "openbf"}, "total",
               "Pressure matched at junctions: total (P + rho u^2/2), static, or openbf (static at bifurcations, "
               "total at 2-vessel joints)"),
        choice("time_stepping", kOpt, {"global", "local"}, "global",
               "global: every vessel takes the network's smallest stable step and every coupling is solved every "
               "step. local: each vessel its own stable step, vessel ends coupled to junctions, beds and the heart "
               "solved every coupling_dt_s (first order in coupling_dt_s there)"),
        choice("riemann_invariant", kOpt, {"exact", "paper"}, "exact",
               "Riemann invariant: exact, or the paper's 4*(c - c0)")}});
  t.push_back({"run",
               "/run",
               "Run control: duration_s for a fixed-length run, or period_s (+ cycles, tolerance) for a periodic run.",
               {number("duration_s", U::Seconds, kOpt, kPos, 1.0, "", "duration", "Length of a fixed-length run"),
                number("period_s", U::Seconds, kOpt, kPos, kNoDefault, "none: a fixed-length run", "period",
                       "Cardiac / inflow period tau of a periodic run; required with a heart"),
                integer("cycles", kOpt, 1, 100000, kNoDefault, "Maximum number of cycles of a periodic run"),
                number("tolerance", U::None, kOpt, kPos, 0.05, "", nullptr,
                       "A periodic run stops when the cycle-to-cycle change J_k is below it"),
                number("output_interval_s", U::Seconds, kOpt, kPos, 5e-4, "", nullptr,
                       "Sampling interval of results.h5 and of J (and of the CSVs unless csv_interval_s is "
                       "given); a whole multiple of numerics.coupling_dt_s"),
                number("csv_interval_s", U::Seconds, kOpt, kPos, kNoDefault, "output_interval_s", nullptr,
                       "Sampling interval of probes.csv, beds.csv and heart.csv; a whole multiple of "
                       "output_interval_s (results.h5 keeps every output_interval_s sample)"),
                number("transport_duration_s", U::Seconds, kOpt, kNonNeg, 0.0, "", nullptr,
                       "Solutes: seconds of long-time transport on the periodic flow after the periodic state "
                       "(docs/transport.md); the default of --transport-duration, which wins")}});
  t.push_back({"vessel",
               "/vessels/<i>",
               "A 1D vessel. Its inlet is x = 0 (a vein's inlet is its distal end). Radius: radius, or radius_in + "
               "radius_out. Stiffness: wave_speed, or young_modulus + wall_thickness.",
               {id("id", kReq, "Unique vessel id (a string; an integer is accepted and becomes a string)"),
                text("name", kOpt, "the id", "Human-readable name"),
                choice("law", kReq, {"artery", "vein", "portal"}, "",
                       "Tube law: artery (alpha = 1/2, beta = 0), vein or portal (alpha = 10, beta = -3/2)"),
                number("length", U::Length, kReq, kPos, kNoDefault, "", "vessel_length", "Length"),
                number("radius", U::Length, kAlt, kPos, kNoDefault, "", "radius", "Uniform reference radius at P0"),
                number("radius_in", U::Length, kAlt, kPos, kNoDefault, "", "radius",
                       "Reference radius at the inlet (x = 0); linear taper to radius_out"),
                number("radius_out", U::Length, kAlt, kPos, kNoDefault, "", "radius", "Reference radius at the outlet"),
                number("wave_speed", U::Speed, kAlt, kPos, kNoDefault, "", "wave_speed",
                       "Reference wave speed c0; K = rho*c0^2/(alpha - beta), uniform"),
                number("young_modulus", U::Pressure, kAlt, kPos, kNoDefault, "", "young_modulus",
                       "Young's modulus E; with wall_thickness gives K(x) from the paper's eq. 4"),
                number("wall_thickness", U::Length, kAlt, kPos, kNoDefault, "", "wall_thickness", "Wall thickness h"),
                number("zeta", U::None, kOpt, kNonNeg, 2.0, "", nullptr,
                       "Velocity-profile order zeta; friction 2*(zeta+2)*pi*mu (2: the paper's 8*pi*mu)"),
                number("P0", U::Pressure, kOpt, kAny, 0.0, "", "pressure", "Reference pressure (the pressure at A0)"),
                number("initial_flow", U::Flow, kOpt, kAny, 0.0, "", "flow", "Flow Q at t = 0"),
                boolean("friction_sqrt_area", "true for veins and portal veins, false for arteries",
                        "Apply the paper's extra sqrt(A/A0) friction factor")}});
  t.push_back(
      {"boundary",
       "/boundaries/<i>",
       "A condition closing one vessel end; the keys allowed depend on type (flow, pressure, "
       "non_reflecting, closed, windkessel3).",
       {id("vessel", kReq, "Id of the vessel whose end this condition closes"),
        choice("end", kReq, {"inlet", "outlet"}, "", "Which end of the vessel: inlet (x = 0) or outlet (x = length)"),
        choice("type", kReq, {"flow", "pressure", "non_reflecting", "windkessel3", "closed"}, "",
               "Kind of boundary condition: prescribed flow, prescribed pressure, incoming Riemann invariant "
               "held at rest, a three-element Windkessel, or closed (Q = 0, conservative)"),
        other("flow", kAlt, "waveform",
              "type flow: the flow waveform [length^3/s, e.g. ml/s with cm]; positive = +x direction"),
        other("pressure", kAlt, "waveform", "type pressure: the pressure waveform [pressure unit of the units block]"),
        boolean("conservative", "false", "type flow: end area from the half-cell mass balance")}});
  t.push_back({"windkessel3",
               "/boundaries/<i>",
               "type windkessel3: R1 in series with (R2 parallel to C), outflow pressure P_out.",
               {number("R1", U::Resistance, kReq, kNonNeg, kNoDefault, "", "resistance",
                       "Proximal (characteristic) resistance"),
                number("R2", U::Resistance, kReq, kPos, kNoDefault, "", "resistance", "Distal (peripheral) resistance"),
                number("C", U::Compliance, kReq, kPos, kNoDefault, "", "compliance", "Compliance"),
                number("P_out", U::Pressure, kOpt, kAny, 0.0, "", "pressure", "Outflow (venous) pressure"),
                number("P_c_init", U::Pressure, kOpt, kAny, kNoDefault, "the vessel's P0", "pressure",
                       "Initial capacitor pressure")}});
  t.push_back({"bed",
               "/beds/<i>",
               "3-compartment RLC microvasculature joining an artery outlet to a vein inlet.",
               {id("id", kReq, "Unique bed id"), text("name", kOpt, "the id", "Human-readable name"),
                id("artery", kReq, "Id of the vessel whose outlet feeds the bed"),
                id("vein", kReq,
                   "Id of the vessel whose inlet receives the bed's outflow (several beds may drain into one vein "
                   "inlet)"),
                number("R_in", U::Resistance, kOpt, kNonNeg, 0.0, "", "resistance",
                       "Series resistance between the artery outlet and C_al"),
                other("arterioles", kReq, "bed_compartment", "Arteriolar compartment (RLC)"),
                other("capillaries", kReq, "bed_compartment", "Capillary compartment (RLC)"),
                other("venules", kReq, "bed_compartment", "Venular compartment (RLC)")}});
  t.push_back(
      {"bed_compartment",
       "/beds/<i>/<arterioles|capillaries|venules>",
       "One compartment of a bed: R and L in series, then C to ground.",
       {number("R", U::Resistance, kReq, kPos, kNoDefault, "", "resistance", "Resistance"),
        number("L", U::Inertance, kOpt, kNonNeg, 0.0, "", "inertance", "Inertance (0: resistive)"),
        number("C", U::Compliance, kReq, kPos, kNoDefault, "", "compliance", "Compliance"),
        number("P_init", U::Pressure, kOpt, kAny, kNoDefault,
               "the artery's P0 (arterioles, capillaries), the vein's P0 (venules)", "pressure", "Initial pressure"),
        number("V0", U::Volume, kOpt, kNonNeg, 0.0, "", "unstressed_volume",
               "Unstressed volume: the blood held at zero pressure, V = V0 + C*P. Changes no pressure or flow; "
               "transport volumes and the total blood volume use it")}});
  t.push_back(
      {"heart",
       "/heart",
       "The four-chamber heart with the pulmonary circulation; its period is run.period_s (required when a "
       "heart is present).",
       {id("aorta", kReq, "Id of the vessel whose inlet the aortic valve feeds"),
        other("venae_cavae", kReq, "",
              "Ids (strings only here) of the vessels whose outlets drain into the right atrium"),
        other("activation", kReq, "", "Activation timing"), other("chambers", kReq, "", "The chambers ra, rv, la, lv"),
        other("valves", kReq, "", "The valves tricuspid, pulmonary, mitral, aortic"),
        other("pulmonary", kReq, "", "The pulmonary circulation")}});
  t.push_back(
      {"heart_activation",
       "/heart/activation",
       "Activation timing within the cycle (the paper's eqs. 16-17); the loader also checks their "
       "consistency with run.period_s.",
       {number("t_ac_s", U::Seconds, kReq, kNonNeg, kNoDefault, "", nullptr, "Start of atrial contraction"),
        number("tau_acp_s", U::Seconds, kReq, kNonNeg, kNoDefault, "", nullptr, "Duration of atrial contraction"),
        number("t_ar_s", U::Seconds, kReq, kNonNeg, kNoDefault, "", nullptr, "Start of atrial relaxation"),
        number("tau_arp_s", U::Seconds, kReq, kNonNeg, kNoDefault, "", nullptr, "Duration of atrial relaxation"),
        number("tau_vcp_s", U::Seconds, kReq, kNonNeg, kNoDefault, "", nullptr, "Duration of ventricular contraction"),
        number("tau_vrp_s", U::Seconds, kReq, kNonNeg, kNoDefault, "", nullptr,
               "Duration of ventricular relaxation")}});
  t.push_back({"chamber",
               "/heart/chambers/<ra|rv|la|lv>",
               "A chamber of time-varying elastance: P = (E_A e(t) + E_B)(V - V0) + S_v dV/dt.",
               {number("E_A", U::Elastance, kReq, kNonNeg, kNoDefault, "", "elastance", "Active elastance amplitude"),
                number("E_B", U::Elastance, kReq, kPos, kNoDefault, "", "elastance", "Baseline (passive) elastance"),
                number("V0", U::Volume, kOpt, kNonNeg, 0.0, "", "volume", "Unstressed volume"),
                number("S_v", U::Resistance, kOpt, kNonNeg, 0.0, "", "resistance", "Viscoelastic coefficient"),
                number("V_init", U::Volume, kReq, kPos, kNoDefault, "", "volume", "Initial volume")}});
  t.push_back({"valve",
               "/heart/valves/<tricuspid|pulmonary|mitral|aortic>",
               "A valve: Delta P = R Q + B Q|Q| + L dQ/dt while open.",
               {number("R", U::Resistance, kReq, kNonNeg, kNoDefault, "", "resistance", "Resistance"),
                number("B", U::Bernoulli, kOpt, kNonNeg, 0.0, "", "valve_bernoulli", "Bernoulli coefficient"),
                number("L", U::Inertance, kReq, kPos, kNoDefault, "", "inertance", "Inertance")}});
  t.push_back({"pulmonary_compartment",
               "/heart/pulmonary/compartments/<i>",
               "A compliant compartment of the pulmonary circulation; the pulmonary valve feeds the first.",
               {id("id", kReq, "Compartment id"),
                number("C", U::Compliance, kReq, kPos, kNoDefault, "", "compliance", "Compliance"),
                number("P_init", U::Pressure, kOpt, kAny, 0.0, "", "pressure", "Initial pressure"),
                number("V0", U::Volume, kOpt, kNonNeg, 0.0, "", "unstressed_volume",
                       "Unstressed volume: the blood held at zero pressure, V = V0 + C*P. Changes no pressure or flow; "
                       "transport volumes and the total blood volume use it")}});
  t.push_back({"pulmonary_link",
               "/heart/pulmonary/links/<i>",
               "A link between pulmonary compartments: R and L in series; \"to\": \"la\" empties into the left "
               "atrium.",
               {id("from", kReq, "Id of the upstream compartment"),
                id("to", kReq, "Id of the downstream compartment, or \"la\" (the left atrium)"),
                number("R", U::Resistance, kReq, kPos, kNoDefault, "", "resistance", "Resistance"),
                number("L", U::Inertance, kOpt, kNonNeg, 0.0, "", "inertance", "Inertance (0: resistive)")}});
  t.push_back(
      {"stenosis",
       "/stenoses/<i>",
       "A stenosis (Young & Tsai 1973): dP = K_v mu/(2 pi r0^3) Q + K_t rho/(2 A0^2) (A0/A_s - 1)^2 Q|Q| + K_u rho "
       "L_s/A0 dQ/dt, K_v = 32 (L_s/D0)(A0/A_s)^2, K_t = 1.52, K_u = 1.2 (docs/model-format.md, 'Stenoses').",
       {text("id", kReq, "", "Stenosis id (unique; overrides name it: stenoses/<id>/<key>)"),
        id("vessel", kReq, "Id of the vessel narrowed"),
        number("position", U::None, kOpt, {0.0, 1.0, true, true}, 0.5, "", nullptr,
               "Where along the vessel, as a fraction of its length from the inlet"),
        number("length", U::Length, kReq, kPos, kNoDefault, "", "vessel_length", "Length L_s of the narrowing"),
        number("area_reduction", U::None, kReq, {0.0, 0.99, false, false}, kNoDefault, "", nullptr,
               "1 - A_s/A0: the fraction of the lumen's area lost (0.75 = a 75 % stenosis by area, 50 % by "
               "diameter; 0 = a segment of length L_s without narrowing)")}});
  t.push_back({"probe",
               "/probes/<i>",
               "Where probes.csv samples P, Q, A: exactly one of x or x_rel.",
               {text("name", kReq, "", "Probe name (column label)"), id("vessel", kReq, "Id of the vessel sampled"),
                number("x", U::Length, kAlt, kNonNeg, kNoDefault, "", nullptr,
                       "Distance from the vessel inlet; must not exceed its length"),
                number("x_rel", U::None, kAlt, kFraction, kNoDefault, "", nullptr,
                       "Position as a fraction of the vessel length")}});
  return t;
}

}  // namespace

const std::vector<ElementKind>& elementKinds() {
  static const std::vector<ElementKind> tables = makeTables();
  return tables;
}

const ElementKind& elementKind(const std::string& name) {
  for (const auto& k : elementKinds())
    if (name == k.name) return k;
  throw std::logic_error("no parameter table '" + name + "'");
}

}  // namespace hemoloop::model
