#include "model/ModelLoader.hpp"
#include "model/Metabolism.hpp"
#include "model/Solutes.hpp"
#include "model/Topology.hpp"

#include "model/DidYouMean.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "model/OpenBFImporter.hpp"
#include "model/ParameterTable.hpp"

namespace hemoloop::model {

using nlohmann::json;

namespace {

std::string formatIssues(const std::string& file, const std::vector<ModelIssue>& issues) {
  std::string s = fmt::format("{}: {} error{} in the model", file, issues.size(), issues.size() == 1 ? "" : "s");
  for (const auto& i : issues) s += fmt::format("\n  {}: {}: {}", file, i.path.empty() ? "/" : i.path, i.message);
  return s;
}

std::string valueText(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

/// A number's factor to SI for the file's units block, computed as the loader always has (the
/// derived units' factors of Units, ModelLoader.hpp), so that a value converts to the same double.
double toSI(UnitKind k, const Units& u) {
  switch (k) {
    case UnitKind::Length:
    case UnitKind::Speed:
      return u.length;
    case UnitKind::Pressure:
      return u.pressure;
    case UnitKind::Flow:
      return u.flow();
    case UnitKind::Volume:
      return u.volume();
    case UnitKind::Resistance:
      return u.resistance();
    case UnitKind::Inertance:
      return u.inertance();
    case UnitKind::Compliance:
      return u.compliance();
    case UnitKind::Elastance:
      return u.elastance();
    case UnitKind::Bernoulli:
      return u.pressure / (u.flow() * u.flow());
    case UnitKind::None:
    case UnitKind::Seconds:
    case UnitKind::Density:
    case UnitKind::Viscosity:
      return 1.0;
  }
  throw std::logic_error("toSI: a unit kind without a factor");
}

/// Issues collected over the whole file.
struct Diagnostics {
  std::vector<ModelIssue> issues;
  /// Ids of elements that were declared but failed to load: references to them are not
  /// reported again (their own errors already are).
  std::set<std::string> brokenVessels;
  void error(const std::string& path, std::string msg) { issues.push_back({path, std::move(msg)}); }
  // Plausibility (model/Plausibility.hpp): judged in the file's units, against the table and the
  // model's own widened ranges.
  UnitSystem units;
  PlausibilityPolicy policy;
  std::vector<ModelIssue> warnings;
  /// Where wanted (model/Overrides.hpp): the unit of every number key read, by JSON path.
  std::map<std::string, std::string>* keyUnits = nullptr;
  void judge(const std::string& path, const std::string& what, const char* quantity, double fileValue) {
    const QuantityRange* q = findQuantity(quantity);
    if (!q) throw std::logic_error(std::string("no plausible range for ") + quantity);
    const auto p = model::judge(*q, fileValue, units, policy);
    if (p.verdict == Plausibility::Verdict::Plausible) return;
    std::string msg = (what.empty() ? "" : what + ": ") + p.message;
    if (p.verdict == Plausibility::Verdict::Absurd)
      error(path, std::move(msg));
    else
      warnings.push_back({path, std::move(msg)});
  }
};

/// A JSON object being read: remembers which keys were used so unknown ones can be reported.
class Obj {
 public:
  Obj(const json& j, std::string path, std::string what, Diagnostics& d)
      : j_(j), path_(std::move(path)), what_(std::move(what)), d_(d) {
    if (!j_.is_object()) {
      d_.error(path_, fmt::format("{}must be a JSON object, got {}", prefix(), valueText(j_)));
      ok_ = false;
    }
  }
  bool ok() const { return ok_; }
  const std::string& path() const { return path_; }
  std::string prefix() const { return what_.empty() ? "" : what_ + ": "; }
  std::string keyPath(const std::string& k) const { return path_ + "/" + k; }

  bool has(const std::string& k) {
    if (!ok_) return false;
    known_.insert(k);
    return j_.contains(k);
  }
  const json* get(const std::string& k, bool required, const char* expected) {
    if (!ok_) return nullptr;
    known_.insert(k);
    auto it = j_.find(k);
    if (it == j_.end()) {
      if (required) d_.error(keyPath(k), fmt::format("{}missing required key '{}' ({})", prefix(), k, expected));
      return nullptr;
    }
    return &*it;
  }
  /// `quantity`: the plausibility table's kind (nullptr: not a physical quantity). A 0 that the
  /// hard range allows means "element absent" (R1 = 0, L = 0, V0 = 0) and is not judged.
  std::optional<double> number(const std::string& k, bool required, Bounds r, double toSI = 1.0, const char* unit = "",
                               const char* quantity = nullptr, bool judgeZero = false) {
    const json* v = get(k, required, "a number");
    if (!v) return std::nullopt;
    if (d_.keyUnits) (*d_.keyUnits)[keyPath(k)] = unit;
    if (!v->is_number()) {
      // NaN and Inf are not JSON; strings such as "NaN" land here too.
      d_.error(keyPath(k), fmt::format("{}'{}' must be a number{}, got {}", prefix(), k,
                                       *unit ? fmt::format(" [{}]", unit) : "", valueText(*v)));
      return std::nullopt;
    }
    const double x = v->get<double>();
    if (!std::isfinite(x) || !r.contains(x)) {
      d_.error(keyPath(k), fmt::format("{}'{}' = {} {}is out of range: must be {}", prefix(), k, valueText(*v),
                                       *unit ? fmt::format("[{}] ", unit) : "", r.text()));
      return std::nullopt;
    }
    if (quantity && (x != 0.0 || judgeZero)) d_.judge(keyPath(k), what_, quantity, x);
    return x * toSI;
  }
  /// A number as its table entry declares it (unit kind, bounds, plausibility quantity).
  std::optional<double> number(const Parameter& p, const Units& u, bool required) {
    const std::string unit = unitText(p.unit, u.lengthName, u.pressureName);
    return number(p.key, required, p.bounds, toSI(p.unit, u), unit.c_str(), p.quantity, p.judgeZero);
  }
  /// Reports a missing key as get() does (for the alternatives an element checks itself).
  void require(const std::string& k, const char* expected) { get(k, true, expected); }
  std::optional<std::string> string(const std::string& k, bool required, const std::vector<std::string>& allowed = {}) {
    const json* v = get(k, required, allowed.empty() ? "a string" : ("one of " + join(allowed)).c_str());
    if (!v) return std::nullopt;
    std::string s;
    if (v->is_string())
      s = v->get<std::string>();
    else if (v->is_number_integer())
      s = std::to_string(v->get<long long>());  // ids may be numbers
    else {
      d_.error(keyPath(k), fmt::format("{}'{}' must be a string, got {}", prefix(), k, valueText(*v)));
      return std::nullopt;
    }
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
      d_.error(keyPath(k), fmt::format("{}'{}' = \"{}\" is not one of {}{}", prefix(), k, s, join(allowed),
                                       suggestion(s, allowed)));
      return std::nullopt;
    }
    return s;
  }
  std::optional<bool> boolean(const std::string& k) {
    const json* v = get(k, false, "true or false");
    if (!v) return std::nullopt;
    if (!v->is_boolean()) {
      d_.error(keyPath(k), fmt::format("{}'{}' must be true or false, got {}", prefix(), k, valueText(*v)));
      return std::nullopt;
    }
    return v->get<bool>();
  }
  std::optional<int> integer(const std::string& k, bool required, int lo, int hi) {
    const json* v = get(k, required, "an integer");
    if (!v) return std::nullopt;
    if (!v->is_number_integer() || v->get<long long>() < lo || v->get<long long>() > hi) {
      d_.error(keyPath(k),
               fmt::format("{}'{}' must be an integer in [{}, {}], got {}", prefix(), k, lo, hi, valueText(*v)));
      return std::nullopt;
    }
    return static_cast<int>(v->get<long long>());
  }
  const json* array(const std::string& k, bool required) {
    const json* v = get(k, required, "an array");
    if (v && !v->is_array()) {
      d_.error(keyPath(k), fmt::format("{}'{}' must be an array, got {}", prefix(), k, valueText(*v)));
      return nullptr;
    }
    return v;
  }
  const json* object(const std::string& k, bool required) {
    const json* v = get(k, required, "an object");
    if (v && !v->is_object()) {
      d_.error(keyPath(k), fmt::format("{}'{}' must be an object, got {}", prefix(), k, valueText(*v)));
      return nullptr;
    }
    return v;
  }

  /// Reports keys that were never asked for. Keys starting with '_' are comments.
  void finish() {
    if (!ok_) return;
    std::vector<std::string> known(known_.begin(), known_.end());
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      const std::string& k = it.key();
      if (k.empty() || k[0] == '_' || known_.count(k)) continue;
      d_.error(keyPath(k), fmt::format("{}unknown key '{}'{} (keys starting with '_' are comments)", prefix(), k,
                                       suggestion(k, known)));
    }
  }

  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
    return s;
  }
  static std::string suggestion(const std::string& k, const std::vector<std::string>& options) {
    return didYouMean(k, options);
  }

 private:
  const json& j_;
  std::string path_, what_;
  Diagnostics& d_;
  std::set<std::string> known_;
  bool ok_ = true;
};

/// An element's values as read through its table (ParameterTable.hpp): numbers in SI, strings,
/// flags; nullopt where absent or refused (its error is reported).
struct Values {
  const ElementKind& kind;
  std::map<std::string, std::optional<double>> numbers;
  std::map<std::string, std::optional<std::string>> strings;
  std::map<std::string, std::optional<bool>> flags;
  /// As read; the key must be a Number or Integer entry of the table (std::logic_error otherwise).
  const std::optional<double>& number(const std::string& key) const {
    static const std::optional<double> none;
    const Parameter& p = kind[key];
    if (p.type != ParamType::Number && p.type != ParamType::Integer)
      throw std::logic_error(fmt::format("'{}' of table '{}' is not a number", key, kind.name));
    const auto it = numbers.find(key);
    return it == numbers.end() ? none : it->second;
  }
  /// As read, else the table's default.
  double numberOr(const std::string& key) const {
    if (const auto& v = number(key)) return *v;
    if (const auto& d = kind[key].defaultValue) return *d;
    throw std::logic_error(fmt::format("'{}' of table '{}' has no default", key, kind.name));
  }
  const std::optional<std::string>& string(const std::string& key) const {
    static const std::optional<std::string> none;
    kind[key];
    const auto it = strings.find(key);
    return it == strings.end() ? none : it->second;
  }
  std::optional<bool> flag(const std::string& key) const {
    kind[key];
    const auto it = flags.find(key);
    return it == flags.end() ? std::nullopt : it->second;
  }
};

std::vector<std::string> optionList(const Parameter& p) { return {p.options.begin(), p.options.end()}; }

/// Reads every entry of the table, in its order: required and optional ones always, alternatives
/// where present (the element's own code checks the group), structured values (Other) never.
Values readParameters(Obj& o, const ElementKind& kind, const Units& u) {
  Values v{kind, {}, {}, {}};
  for (const Parameter& p : kind.parameters) {
    if (p.type == ParamType::Other) continue;
    if (p.need == Need::Alternative && !o.has(p.key)) continue;
    const bool required = p.need != Need::Optional;
    switch (p.type) {
      case ParamType::Number:
        v.numbers[p.key] = o.number(p, u, required);
        break;
      case ParamType::Integer:
        if (auto x = o.integer(p.key, required, int(p.bounds.lo), int(p.bounds.hi)))
          v.numbers[p.key] = double(*x);
        else
          v.numbers[p.key] = std::nullopt;
        break;
      case ParamType::Boolean:
        v.flags[p.key] = o.boolean(p.key);
        break;
      case ParamType::Enum:
        v.strings[p.key] = o.string(p.key, required, optionList(p));
        break;
      case ParamType::Id:
      case ParamType::Text:
        v.strings[p.key] = o.string(p.key, required);
        break;
      case ParamType::Other:
        break;
    }
  }
  return v;
}

Units readUnits(Obj& root, Diagnostics& d) {
  Units u;
  const json* uj = root.object("units", false);
  if (!uj) return u;
  Obj o(*uj, "/units", "units", d);
  // The names and factors are the plausibility table's (one list of units, model/Plausibility.hpp).
  auto read = [&](const char* key, const std::vector<std::pair<const char*, double>>& table, double& factor,
                  std::string& name) {
    std::vector<std::string> names;
    for (const auto& [n, f] : table) names.push_back(n);
    if (auto s = o.string(key, false, names))
      for (const auto& [n, f] : table)
        if (*s == n) factor = f, name = n;
  };
  read("length", fileLengthUnits(), u.length, u.lengthName);
  read("pressure", filePressureUnits(), u.pressure, u.pressureName);
  o.finish();
  return u;
}

/// "plausibility": {"reason": "...", "off": true} or {"reason": "...", "ranges": {"vessel_length": [lo, hi]}}
/// (SI, the table's units). A model that leaves the human range says why.
PlausibilityPolicy readPlausibilityPolicy(const json& j, Diagnostics& d) {
  PlausibilityPolicy p;
  Obj o(j, "/plausibility", "plausibility", d);
  if (!o.ok()) return p;
  auto reason = o.string("reason", true);
  p.reason = reason.value_or("");
  if (reason && reason->find_first_not_of(" \t") == std::string::npos)
    d.error("/plausibility/reason", "plausibility: 'reason' must say why this model leaves the human ranges");
  p.off = o.boolean("off").value_or(false);
  if (const json* rs = o.object("ranges", false)) {
    std::vector<std::string> names;
    for (const auto& q : quantityRanges()) names.push_back(q.name);
    for (auto it = rs->begin(); it != rs->end(); ++it) {
      const std::string path = "/plausibility/ranges/" + it.key();
      const QuantityRange* q = findQuantity(it.key());
      if (!q) {
        d.error(path, fmt::format("plausibility: unknown quantity '{}'{}; known: {}", it.key(),
                                  didYouMean(it.key(), names), Obj::join(names)));
        continue;
      }
      const json& r = it.value();
      if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number() ||
          !(r[0].get<double>() <= r[1].get<double>())) {
        d.error(path,
                fmt::format("plausibility: '{}' must be [low, high] in {}, got {}", it.key(), q->siUnit, valueText(r)));
        continue;
      }
      p.widened[it.key()] = {r[0].get<double>(), r[1].get<double>()};
    }
  }
  o.finish();
  return p;
}

std::optional<Waveform> readWaveform(const json& j, const std::string& path, const std::string& what, double toSI,
                                     const std::string& unitText, Diagnostics& d) {
  const char* unit = unitText.c_str();
  Obj o(j, path, what, d);
  if (!o.ok()) return std::nullopt;
  std::optional<Waveform> w;
  int kinds = 0;
  if (o.has("constant")) {
    ++kinds;
    if (auto v = o.number("constant", true, Bounds::any(), 1.0, unit)) w = Waveform::constant(*v);
  }
  if (const json* g = o.object("gaussian", false)) {
    ++kinds;
    Obj go(*g, path + "/gaussian", what, d);
    auto peak = go.number("peak", true, Bounds::any(), 1.0, unit);
    auto t0 = go.number("t0_s", true, Bounds::any(), 1.0, "s");
    auto tau = go.number("tau_s", true, Bounds::positive(), 1.0, "s");
    go.finish();
    if (peak && t0 && tau) w = Waveform::gaussian(*peak, *t0, *tau);
  }
  if (const json* f = o.object("fourier", false)) {
    ++kinds;
    Obj fo(*f, path + "/fourier", what, d);
    auto T = fo.number("period_s", true, Bounds::positive(), 1.0, "s");
    auto a0 = fo.number("a0", true, Bounds::any(), 1.0, unit);
    auto scale = fo.number("scale", false, Bounds::any());
    std::vector<std::pair<double, double>> h;
    bool good = true;
    if (const json* hs = fo.array("harmonics", true)) {
      for (std::size_t n = 0; n < hs->size(); ++n) {
        Obj ho((*hs)[n], fmt::format("{}/fourier/harmonics/{}", path, n), what, d);
        auto a = ho.number("amplitude", true, Bounds::any(), 1.0, unit);
        auto p = ho.number("phase_rad", true, Bounds::any());
        ho.finish();
        if (a && p)
          h.emplace_back(*a, *p);
        else
          good = false;
      }
    } else
      good = false;
    fo.finish();
    if (T && a0 && good) w = Waveform::fourier(*T, *a0, h, scale.value_or(1.0));
  }
  if (const json* t = o.object("table", false)) {
    ++kinds;
    Obj to(*t, path + "/table", what, d);
    const json* ts = to.array("t_s", true);
    const json* vs = to.array("values", true);
    auto periodic = to.boolean("periodic");
    to.finish();
    if (ts && vs) {
      std::vector<double> tv, vv;
      bool good = true;
      for (const auto& x : *ts) good = good && x.is_number() && (tv.push_back(x.get<double>()), true);
      for (const auto& x : *vs) good = good && x.is_number() && (vv.push_back(x.get<double>()), true);
      if (!good)
        d.error(path + "/table", fmt::format("{}: table entries must be numbers", what));
      else if (tv.size() != vv.size() || tv.size() < 2)
        d.error(path + "/table", fmt::format("{}: 't_s' and 'values' must have the same length >= 2 (got {} and {})",
                                             what, tv.size(), vv.size()));
      else if (!std::is_sorted(tv.begin(), tv.end()) || std::adjacent_find(tv.begin(), tv.end()) != tv.end())
        d.error(path + "/table/t_s", fmt::format("{}: times must increase strictly", what));
      else
        w = Waveform::table(tv, vv, periodic.value_or(false));
    }
  }
  o.finish();
  if (kinds != 1) {
    d.error(path, fmt::format("{}: give exactly one of constant, table, fourier, gaussian (got {})", what, kinds));
    return std::nullopt;
  }
  if (w) w->scale(toSI);
  return w;
}

/// A prescribed signal is judged by its extremes over one period (or the first 2 s).
void judgeWaveform(const Waveform& w, double toSI, const std::string& path, const std::string& what,
                   const char* quantity, Diagnostics& d) {
  const double span = w.period() > 0 ? w.period() : 2.0;
  constexpr int kSamples = 2000;
  double lo = INFINITY, hi = -INFINITY;
  for (int k = 0; k <= kSamples; ++k) {
    const double v = w(span * k / kSamples) / toSI;
    lo = std::min(lo, v), hi = std::max(hi, v);
  }
  const std::size_t before = d.warnings.size() + d.issues.size();
  d.judge(path, what + " (largest value)", quantity, hi);
  if (d.warnings.size() + d.issues.size() == before) d.judge(path, what + " (smallest value)", quantity, lo);
}

void readVessel(const json& j, std::size_t idx, const Units& u, Model& m, Diagnostics& d) {
  const std::string path = fmt::format("/vessels/{}", idx);
  std::string what = fmt::format("vessel #{}", idx);
  if (j.is_object() && j.contains("id") && (j["id"].is_string() || j["id"].is_number_integer()))
    what = fmt::format("vessel '{}'",
                       j["id"].is_string() ? j["id"].get<std::string>() : std::to_string(j["id"].get<long long>()));
  if (j.is_object() && j.contains("name") && j["name"].is_string()) what += " (" + j["name"].get<std::string>() + ")";
  Obj o(j, path, what, d);
  if (!o.ok()) return;
  VesselSpec v;
  const std::string L = u.lengthName, P = u.pressureName;
  const Values x = readParameters(o, elementKind("vessel"), u);
  // The two groups of alternatives: radius or radius_in + radius_out; wave_speed or
  // young_modulus + wall_thickness.
  std::optional<double> rin, rout;
  if (o.has("radius")) {
    rin = rout = x.number("radius");
    if (o.has("radius_in") || o.has("radius_out"))
      d.error(path, fmt::format("{}: give either 'radius' or 'radius_in' and 'radius_out', not both", what));
  } else {
    for (const char* k : {"radius_in", "radius_out"})
      if (!o.has(k)) o.require(k, "a number");
    rin = x.number("radius_in"), rout = x.number("radius_out");
  }
  const bool hasC = o.has("wave_speed");
  const bool hasE = o.has("young_modulus") || o.has("wall_thickness");
  if (hasC && hasE)
    d.error(path, fmt::format("{}: give either 'wave_speed' or 'young_modulus' and 'wall_thickness', not both", what));
  else if (!hasC && !hasE)
    d.error(path, fmt::format("{}: missing stiffness: give 'wave_speed' [{}/s] or 'young_modulus' [{}] and "
                              "'wall_thickness' [{}]",
                              what, L, P, L));
  if (hasC) v.waveSpeed = x.number("wave_speed");
  if (hasE) {
    for (const char* k : {"young_modulus", "wall_thickness"})
      if (!o.has(k)) o.require(k, "a number");
    v.youngModulus = x.number("young_modulus");
    v.wallThickness = x.number("wall_thickness");
  }
  o.finish();
  const auto &id = x.string("id"), &name = x.string("name"), &law = x.string("law");
  const auto& length = x.number("length");
  const bool stiffOk = (hasC && v.waveSpeed) || (hasE && v.youngModulus && v.wallThickness);
  if (!id || !law || !length || !rin || !rout || !stiffOk || (hasC && hasE)) {
    if (id) d.brokenVessels.insert(*id);
    return;
  }
  v.id = *id;
  v.name = name.value_or(*id);
  v.lawName = *law;
  v.law = physics::TubeLaw::fromName(*law);
  v.length = *length;
  v.radiusIn = *rin;
  v.radiusOut = *rout;
  v.zeta = x.numberOr("zeta");
  v.P0 = x.numberOr("P0");
  v.initialFlow = x.numberOr("initial_flow");
  v.frictionSqrtArea = x.flag("friction_sqrt_area").value_or(v.law.kind() == physics::LawKind::Vein);
  if (m.vesselIndex(v.id) >= 0) {
    d.error(path + "/id", fmt::format("{}: duplicate vessel id '{}'", what, v.id));
    return;
  }
  m.vessels.push_back(std::move(v));
}

std::optional<EndRef> readEndRef(Obj& o, const Model& m, Diagnostics& d) {
  auto vid = o.string("vessel", true);
  auto end = o.string("end", true, {"inlet", "outlet"});
  if (!vid || !end) return std::nullopt;
  const int vi = m.vesselIndex(*vid);
  if (vi < 0 && d.brokenVessels.count(*vid)) return std::nullopt;
  if (vi < 0) {
    std::vector<std::string> ids;
    for (const auto& v : m.vessels) ids.push_back(v.id);
    d.error(o.keyPath("vessel"),
            fmt::format("{}unknown vessel id '{}'{}", o.prefix(), *vid, Obj::suggestion(*vid, ids)));
    return std::nullopt;
  }
  return EndRef{vi, *end == "inlet" ? End::Inlet : End::Outlet};
}

void readBoundary(const json& j, std::size_t idx, const Units& u, Model& m, Diagnostics& d) {
  const std::string path = fmt::format("/boundaries/{}", idx);
  std::string label = fmt::format("boundary #{}", idx);
  if (j.is_object() && j.contains("vessel") && j.contains("end") && j["end"].is_string())
    label +=
        fmt::format(" (vessel '{}' {})", j["vessel"].is_string() ? j["vessel"].get<std::string>() : j["vessel"].dump(),
                    j["end"].get<std::string>());
  Obj o(j, path, label, d);
  if (!o.ok()) return;
  auto at = readEndRef(o, m, d);
  auto type = o.string("type", true, {"flow", "pressure", "non_reflecting", "windkessel3", "closed"});
  BoundarySpec b;
  bool good = at && type;
  const std::string what = at ? fmt::format("boundary at vessel '{}' {}", m.vessels[at->vessel].id, endName(at->end))
                              : fmt::format("boundary #{}", idx);
  if (type && *type == "flow") {
    b.kind = BoundarySpec::Kind::Flow;
    const json* w = o.get("flow", true, "a waveform object");
    auto wf = w ? readWaveform(*w, path + "/flow", what, u.flow(), u.lengthName + "^3/s", d) : std::nullopt;
    if (wf) judgeWaveform(*wf, u.flow(), path + "/flow", what, "flow", d);
    b.conservative = o.boolean("conservative").value_or(false);
    good = good && wf.has_value();
    if (wf) b.signal = *wf;
  } else if (type && *type == "closed") {
    b.kind = BoundarySpec::Kind::Flow;
    b.signal = Waveform::constant(0.0);
    b.conservative = true;
  } else if (type && *type == "pressure") {
    b.kind = BoundarySpec::Kind::Pressure;
    const json* w = o.get("pressure", true, "a waveform object");
    auto wf = w ? readWaveform(*w, path + "/pressure", what, u.pressure, u.pressureName, d) : std::nullopt;
    if (wf) judgeWaveform(*wf, u.pressure, path + "/pressure", what, "pressure", d);
    good = good && wf.has_value();
    if (wf) b.signal = *wf;
  } else if (type && *type == "non_reflecting") {
    b.kind = BoundarySpec::Kind::NonReflecting;
  } else if (type && *type == "windkessel3") {
    b.kind = BoundarySpec::Kind::Windkessel3;
    const Values x = readParameters(o, elementKind("windkessel3"), u);
    const auto &R1 = x.number("R1"), &R2 = x.number("R2"), &Cc = x.number("C");
    good = good && R1 && R2 && Cc;
    if (good) {
      b.R1 = *R1, b.R2 = *R2, b.C = *Cc, b.Pout = x.numberOr("P_out");
      b.initialCapacitorPressure = x.number("P_c_init");
    }
  }
  o.finish();
  if (!good) return;
  b.at = *at;
  if (b.kind == BoundarySpec::Kind::Windkessel3)
    b.Pc0 = b.initialCapacitorPressure.value_or(m.vessels[b.at.vessel].P0);  // start near the vessel's rest state
  m.boundaries.push_back(std::move(b));
}

void readJunction(const json& j, std::size_t idx, Model& m, Diagnostics& d) {
  const std::string path = fmt::format("/junctions/{}", idx);
  std::string what = fmt::format("junction #{}", idx);
  if (j.is_object() && j.contains("id") && j["id"].is_string())
    what = fmt::format("junction '{}'", j["id"].get<std::string>());
  Obj o(j, path, what, d);
  if (!o.ok()) return;
  JunctionSpec js;
  js.id = o.string("id", true).value_or(fmt::format("#{}", idx));
  bool good = true;
  for (const char* key : {"outlets", "inlets"}) {
    const json* arr = o.array(key, false);
    if (!arr) continue;
    for (std::size_t k = 0; k < arr->size(); ++k) {
      const json& e = (*arr)[k];
      std::string vid;
      if (e.is_string())
        vid = e.get<std::string>();
      else if (e.is_number_integer())
        vid = std::to_string(e.get<long long>());
      else {
        d.error(fmt::format("{}/{}/{}", path, key, k),
                fmt::format("{}: vessel ids must be strings, got {}", what, valueText(e)));
        good = false;
        continue;
      }
      const int vi = m.vesselIndex(vid);
      if (vi < 0 && d.brokenVessels.count(vid)) {
        good = false;
        continue;
      }
      if (vi < 0) {
        d.error(fmt::format("{}/{}/{}", path, key, k), fmt::format("{}: unknown vessel id '{}'", what, vid));
        good = false;
        continue;
      }
      js.ends.push_back({vi, std::string(key) == "outlets" ? End::Outlet : End::Inlet});
    }
  }
  o.finish();
  if (!good) return;
  if (js.ends.size() < 2 || js.ends.size() > 4) {
    d.error(path, fmt::format("{}: a junction joins 2 to 4 vessel ends, got {}", what, js.ends.size()));
    return;
  }
  for (std::size_t a = 0; a < js.ends.size(); ++a)
    for (std::size_t b = a + 1; b < js.ends.size(); ++b)
      if (js.ends[a].vessel == js.ends[b].vessel) {
        d.error(path, fmt::format("{}: joins vessel '{}' to itself ({} and {}): a loop with no way in or out", what,
                                  m.vessels[js.ends[a].vessel].id, endName(js.ends[a].end), endName(js.ends[b].end)));
        return;
      }
  for (const auto& other : m.junctions)
    if (other.id == js.id) {
      d.error(path + "/id", fmt::format("{}: duplicate junction id '{}'", what, js.id));
      return;
    }
  const auto outlets =
      std::count_if(js.ends.begin(), js.ends.end(), [](const EndRef& e) { return e.end == End::Outlet; });
  if (outlets == 0 || outlets == static_cast<long>(js.ends.size())) {
    d.error(path, fmt::format("{}: every vessel meets it with its {}; blood must come in through at least one outlet "
                              "and leave through at least one inlet",
                              what, outlets == 0 ? "inlet" : "outlet"));
    return;
  }
  m.junctions.push_back(std::move(js));
}

void readBed(const json& j, std::size_t idx, const Units& u, Model& m, Diagnostics& d) {
  const std::string path = fmt::format("/beds/{}", idx);
  std::string what = fmt::format("bed #{}", idx);
  if (j.is_object() && j.contains("id") && j["id"].is_string())
    what = fmt::format("bed '{}'", j["id"].get<std::string>());
  Obj o(j, path, what, d);
  if (!o.ok()) return;
  BedSpec b;
  const Values x = readParameters(o, elementKind("bed"), u);
  b.id = x.string("id").value_or("");
  b.name = x.string("name").value_or(b.id);
  const auto &art = x.string("artery"), &vein = x.string("vein");
  b.Rin = x.numberOr("R_in");
  bool good = !b.id.empty();
  for (const std::string ref : {"artery", "vein"}) {
    const auto& id = ref == "artery" ? art : vein;
    if (!id) {
      good = false;
      continue;
    }
    const int vi = m.vesselIndex(*id);
    if (vi < 0) {
      if (!d.brokenVessels.count(*id)) d.error(path + "/" + ref, fmt::format("{}: unknown vessel id '{}'", what, *id));
      good = false;
    } else
      (ref == "artery" ? b.artery : b.vein) = vi;
  }
  const char* names[3] = {"arterioles", "capillaries", "venules"};
  bool pinit[3] = {false, false, false};
  for (int k = 0; k < 3; ++k) {
    const json* cj = o.object(names[k], true);
    if (!cj) {
      good = false;
      continue;
    }
    Obj co(*cj, path + "/" + names[k], what + " " + names[k], d);
    const Values c = readParameters(co, elementKind("bed_compartment"), u);
    co.finish();
    const auto &r = c.number("R"), &cc = c.number("C"), &p = c.number("P_init");
    if (!r || !cc) {
      good = false;
      continue;
    }
    b.c[k] = {*r, c.numberOr("L"), *cc, p.value_or(0.0), c.numberOr("V0")};
    pinit[k] = p.has_value();
  }
  o.finish();
  if (!good) return;
  // Unset initial pressures start at the rest pressure of the vessel on that side.
  for (int k = 0; k < 3; ++k)
    if (!pinit[k]) b.c[k].Pinit = k < 2 ? m.vessels[b.artery].P0 : m.vessels[b.vein].P0;
  for (const auto& other : m.beds)
    if (other.id == b.id) {
      d.error(path + "/id", fmt::format("{}: duplicate bed id '{}'", what, b.id));
      return;
    }
  m.beds.push_back(std::move(b));
}

void readHeart(const json& j, const Units& u, Model& m, Diagnostics& d) {
  Obj o(j, "/heart", "heart", d);
  if (!o.ok()) return;
  HeartSpec h;
  bool good = true;
  auto vesselRef = [&](const std::string& id, const std::string& path) {
    const int vi = m.vesselIndex(id);
    if (vi < 0 && !d.brokenVessels.count(id)) d.error(path, fmt::format("heart: unknown vessel id '{}'", id));
    if (vi < 0) good = false;
    return vi;
  };
  if (auto a = o.string("aorta", true))
    h.aorta = vesselRef(*a, "/heart/aorta");
  else
    good = false;
  if (const json* vc = o.array("venae_cavae", true)) {
    for (std::size_t k = 0; k < vc->size(); ++k) {
      const json& e = (*vc)[k];
      if (!e.is_string()) {
        d.error(fmt::format("/heart/venae_cavae/{}", k), "heart: vessel ids must be strings");
        good = false;
        continue;
      }
      h.venaeCavae.push_back(vesselRef(e.get<std::string>(), fmt::format("/heart/venae_cavae/{}", k)));
    }
    if (vc->empty())
      d.error("/heart/venae_cavae", "heart: at least one vena cava must drain into the right atrium"), good = false;
  } else
    good = false;
  if (const json* a = o.object("activation", true)) {
    Obj ao(*a, "/heart/activation", "heart activation", d);
    const Values x = readParameters(ao, elementKind("heart_activation"), u);
    ao.finish();
    for (const auto& [key, value] : x.numbers) good = good && value.has_value();
    if (good) {
      h.tAc = *x.number("t_ac_s"), h.tauAcp = *x.number("tau_acp_s"), h.tAr = *x.number("t_ar_s");
      h.tauArp = *x.number("tau_arp_s"), h.tauVcp = *x.number("tau_vcp_s"), h.tauVrp = *x.number("tau_vrp_s");
    }
  } else
    good = false;
  const char* chamberNames[4] = {"ra", "rv", "la", "lv"};
  if (const json* cs = o.object("chambers", true)) {
    Obj co(*cs, "/heart/chambers", "heart chambers", d);
    for (int c = 0; c < 4; ++c) {
      const json* cj = co.object(chamberNames[c], true);
      if (!cj) {
        good = false;
        continue;
      }
      Obj ch(*cj, std::string("/heart/chambers/") + chamberNames[c], std::string("heart chamber ") + chamberNames[c],
             d);
      const Values x = readParameters(ch, elementKind("chamber"), u);
      ch.finish();
      const auto &ea = x.number("E_A"), &eb = x.number("E_B"), &vi = x.number("V_init");
      if (!ea || !eb || !vi) {
        good = false;
        continue;
      }
      h.chambers[c] = {*ea, *eb, x.numberOr("V0"), x.numberOr("S_v"), *vi};
    }
    co.finish();
  } else
    good = false;
  const char* valveNames[4] = {"tricuspid", "pulmonary", "mitral", "aortic"};
  if (const json* vs = o.object("valves", true)) {
    Obj vo(*vs, "/heart/valves", "heart valves", d);
    for (int v = 0; v < 4; ++v) {
      const json* vj = vo.object(valveNames[v], true);
      if (!vj) {
        good = false;
        continue;
      }
      Obj va(*vj, std::string("/heart/valves/") + valveNames[v], std::string(valveNames[v]) + " valve", d);
      const Values x = readParameters(va, elementKind("valve"), u);
      va.finish();
      const auto &r = x.number("R"), &l = x.number("L");
      if (!r || !l) {
        good = false;
        continue;
      }
      h.valves[v] = {*r, x.numberOr("B"), *l};
    }
    vo.finish();
  } else
    good = false;
  if (const json* pj = o.object("pulmonary", true)) {
    Obj po(*pj, "/heart/pulmonary", "pulmonary circulation", d);
    if (const json* cs = po.array("compartments", true)) {
      for (std::size_t k = 0; k < cs->size(); ++k) {
        Obj co((*cs)[k], fmt::format("/heart/pulmonary/compartments/{}", k),
               fmt::format("pulmonary compartment #{}", k), d);
        const Values x = readParameters(co, elementKind("pulmonary_compartment"), u);
        co.finish();
        const auto& id = x.string("id");
        const auto& c = x.number("C");
        if (!id || !c) {
          good = false;
          continue;
        }
        h.compartments.push_back({*id, *c, x.numberOr("P_init"), x.numberOr("V0")});
      }
      if (cs->empty())
        d.error("/heart/pulmonary/compartments", "pulmonary circulation: needs at least one compartment"), good = false;
    } else
      good = false;
    auto compIndex = [&](const std::string& id) {
      for (std::size_t k = 0; k < h.compartments.size(); ++k)
        if (h.compartments[k].id == id) return static_cast<int>(k);
      return -2;
    };
    bool toLA = false;
    if (const json* ls = po.array("links", true)) {
      for (std::size_t k = 0; k < ls->size(); ++k) {
        const std::string path = fmt::format("/heart/pulmonary/links/{}", k);
        Obj lo((*ls)[k], path, fmt::format("pulmonary link #{}", k), d);
        const Values x = readParameters(lo, elementKind("pulmonary_link"), u);
        lo.finish();
        const auto &from = x.string("from"), &to = x.string("to");
        const auto& r = x.number("R");
        if (!from || !to || !r) {
          good = false;
          continue;
        }
        model::HeartSpec::Link link{compIndex(*from), *to == "la" ? -1 : compIndex(*to), *r, x.numberOr("L")};
        if (link.from < 0)
          d.error(path + "/from", fmt::format("pulmonary link #{}: unknown compartment '{}'", k, *from)), good = false;
        if (link.to == -2)
          d.error(path + "/to", fmt::format("pulmonary link #{}: unknown compartment '{}' (or \"la\")", k, *to)),
              good = false;
        toLA = toLA || link.to == -1;
        h.links.push_back(link);
      }
    } else
      good = false;
    if (good && !toLA)
      d.error("/heart/pulmonary/links", "pulmonary circulation: no link empties into the left atrium (\"to\": \"la\")"),
          good = false;
    po.finish();
  } else
    good = false;
  o.finish();
  if (!good) return;
  m.heart = std::move(h);
}

/// A closed loop must be one piece: every vessel reachable from the heart through junctions,
/// beds and the heart itself.
void checkConnected(const Model& m, Diagnostics& d) {
  if (!m.heart || m.vessels.empty()) return;
  const std::size_t n = m.vessels.size();
  std::vector<std::vector<int>> adj(n);
  auto link = [&](int a, int b) { adj[a].push_back(b), adj[b].push_back(a); };
  for (const auto& j : m.junctions)
    for (std::size_t k = 1; k < j.ends.size(); ++k) link(j.ends[0].vessel, j.ends[k].vessel);
  for (const auto& b : m.beds) link(b.artery, b.vein);
  for (int vc : m.heart->venaeCavae) link(m.heart->aorta, vc);
  for (const auto& s : m.stenoses) link(s.upstream, s.downstream);
  std::vector<bool> seen(n, false);
  std::vector<int> stack = {m.heart->aorta};
  seen[m.heart->aorta] = true;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int w : adj[v])
      if (!seen[w]) seen[w] = true, stack.push_back(w);
  }
  std::vector<std::string> lost;
  for (std::size_t v = 0; v < n; ++v)
    if (!seen[v]) lost.push_back(fmt::format("'{}'", m.vessels[v].id));
  if (!lost.empty())
    d.error("/vessels", fmt::format("the network is disconnected: {} vessel{} cannot be reached from the heart through "
                                    "junctions and beds: {}",
                                    lost.size(), lost.size() == 1 ? "" : "s", Obj::join(lost)));
}

void checkHeartTiming(const Model& m, Diagnostics& d) {
  if (!m.heart) return;
  if (!m.run.period) {
    d.error("/run/period_s", "a model with a heart needs run.period_s (the cardiac period)");
    return;
  }
  const auto& h = *m.heart;
  const double T = *m.run.period;
  auto bad = [&](const std::string& key, const std::string& why) {
    d.error("/heart/activation/" + key, "heart activation: " + why);
  };
  if (!(h.tauAcp > 0) || !(h.tauArp > 0) || !(h.tauVcp > 0) || !(h.tauVrp > 0))
    bad("tau_acp_s", "contraction and relaxation durations must be > 0");
  if (h.tAc + h.tauAcp > h.tAr + 1e-12)
    bad("t_ar_s",
        fmt::format("atrial relaxation starts at t_ar = {:g} s, before contraction ends at t_ac + tau_acp = {:g} s",
                    h.tAr, h.tAc + h.tauAcp));
  if (h.tAr > T) bad("t_ar_s", fmt::format("t_ar = {:g} s is beyond the period {:g} s", h.tAr, T));
  if (h.tAr + h.tauArp - T > h.tAc)
    bad("tau_arp_s",
        fmt::format(
            "atrial relaxation (ends at {:g} s into the next cycle) overlaps the next contraction at t_ac = {:g} s",
            h.tAr + h.tauArp - T, h.tAc));
  if (h.tauVcp + h.tauVrp > T)
    bad("tau_vrp_s", fmt::format("ventricular contraction + relaxation = {:g} s is longer than the period {:g} s",
                                 h.tauVcp + h.tauVrp, T));
}

void readProbe(const json& j, std::size_t idx, const Units& u, Model& m, Diagnostics& d) {
  const std::string path = fmt::format("/probes/{}", idx);
  Obj o(j, path, fmt::format("probe #{}", idx), d);
  if (!o.ok()) return;
  const Values v = readParameters(o, elementKind("probe"), u);
  o.finish();
  const auto &name = v.string("name"), &vid = v.string("vessel");
  const auto &x = v.number("x"), &rel = v.number("x_rel");
  if (!name || !vid) return;
  const int vi = m.vesselIndex(*vid);
  if (vi < 0 && d.brokenVessels.count(*vid)) return;
  if (vi < 0) {
    d.error(path + "/vessel", fmt::format("probe '{}': unknown vessel id '{}'", *name, *vid));
    return;
  }
  if (o.has("x") == o.has("x_rel")) {
    d.error(path, fmt::format("probe '{}': give exactly one of 'x' [{}] or 'x_rel' (fraction of the length)", *name,
                              u.lengthName));
    return;
  }
  if (!(x || rel)) return;  // refused: its error is reported
  const double L = m.vessels[vi].length;
  const double xx = x ? *x : *rel * L;
  if (xx > L * (1 + 1e-12)) {
    d.error(path + "/x", fmt::format("probe '{}': x = {:g} {} is beyond the end of vessel '{}' (length {:g} {})", *name,
                                     xx / u.length, u.lengthName, m.vessels[vi].id, L / u.length, u.lengthName));
    return;
  }
  m.probes.push_back({*name, vi, std::min(xx, L)});
}

/// clinical_sites: {"brachial": {"vessel": "15", "site": "outlet"}, ...}; names from a fixed list,
/// vessels must exist, site one of inlet/midpoint/outlet (default midpoint).
const std::vector<std::string> kClinicalSiteNames = {
    "brachial", "radial", "carotid", "femoral", "supraceliac_aorta", "infrarenal_aorta", "portal_vein", "hepatic_vein"};

void readClinicalSites(const json& j, Model& m, Diagnostics& d) {
  Obj root(j, "/clinical_sites", "clinical_sites", d);
  if (!root.ok()) return;
  for (const auto& name : kClinicalSiteNames) {
    const json* sj = root.object(name, false);
    if (!sj) continue;
    const std::string path = "/clinical_sites/" + name;
    Obj o(*sj, path, "clinical site '" + name + "'", d);
    if (!o.ok()) continue;
    auto vid = o.string("vessel", true);
    auto site = o.string("site", false, {"inlet", "midpoint", "outlet"});
    o.finish();
    if (!vid) continue;
    const int vi = m.vesselIndex(*vid);
    if (vi < 0) {
      if (!d.brokenVessels.count(*vid))
        d.error(path + "/vessel", fmt::format("clinical site '{}': unknown vessel id '{}'", name, *vid));
      continue;
    }
    const int s = !site ? 1 : *site == "inlet" ? 0 : *site == "midpoint" ? 1 : 2;
    m.clinicalSites[name] = {vi, s};
  }
  root.finish();
}

/// A stenosis on a vessel (StenosisSpec): read now, applied by splitAtStenoses once every part
/// has been read.
void readStenosis(const json& j, std::size_t idx, const Units& u, Model& m, Diagnostics& d) {
  const std::string path = fmt::format("/stenoses/{}", idx);
  std::string what = fmt::format("stenosis #{}", idx);
  if (j.is_object() && j.contains("id") && j["id"].is_string())
    what = fmt::format("stenosis '{}'", j["id"].get<std::string>());
  Obj o(j, path, what, d);
  if (!o.ok()) return;
  const Values x = readParameters(o, elementKind("stenosis"), u);
  o.finish();
  const auto &id = x.string("id"), &vid = x.string("vessel");
  const auto &len = x.number("length"), &red = x.number("area_reduction");
  if (!id || !vid || !len || !red || (o.has("position") && !x.number("position"))) return;
  const int vi = m.vesselIndex(*vid);
  if (vi < 0) {
    if (!d.brokenVessels.count(*vid)) d.error(path + "/vessel", fmt::format("{}: unknown vessel id '{}'", what, *vid));
    return;
  }
  for (const auto& s : m.stenoses)
    if (s.id == *id) {
      d.error(path + "/id", fmt::format("{}: duplicate stenosis id '{}'", what, *id));
      return;
    }
  StenosisSpec s;
  s.id = *id;
  s.upstream = vi;
  s.position = x.numberOr("position");
  s.length = *len;
  s.areaReduction = *red;
  m.stenoses.push_back(s);
}

/// Splits every vessel that carries a stenosis at its position: the vessel keeps its id and its
/// inlet and ends at the stenosis; a new vessel "<id>_distal" (after the stenosis) takes its outlet
/// and whatever was attached there (boundary, junction end, bed, vena cava of the heart) and the
/// probes beyond the split. One stenosis per vessel.
void splitAtStenoses(Model& m, Diagnostics& d) {
  for (std::size_t k = 0; k < m.stenoses.size(); ++k) {
    auto& st = m.stenoses[k];
    const int v = st.upstream;
    for (std::size_t i = 0; i < k; ++i)
      if (m.stenoses[i].upstream == v) {
        d.error(fmt::format("/stenoses/{}/vessel", k),
                fmt::format("stenosis '{}': vessel '{}' already has stenosis '{}' "
                            "(one per vessel)",
                            st.id, m.vessels[v].id, m.stenoses[i].id));
        return;
      }
    VesselSpec up = m.vessels[std::size_t(v)];
    VesselSpec down = up;
    const double xs = st.position * up.length;
    const double rs = up.radiusIn + (up.radiusOut - up.radiusIn) * st.position;  // the linear taper
    up.length = xs, up.radiusOut = rs;
    down.length -= xs, down.radiusIn = rs;
    down.id = up.id + "_distal";
    down.name = up.name + " (distal to stenosis '" + st.id + "')";
    if (m.vesselIndex(down.id) >= 0) {
      d.error(fmt::format("/stenoses/{}", k),
              fmt::format("stenosis '{}': the model already has a vessel '{}', the name of "
                          "the segment after the stenosis",
                          st.id, down.id));
      return;
    }
    const int w = int(m.vessels.size());
    m.vessels[std::size_t(v)] = std::move(up);
    m.vessels.push_back(std::move(down));
    st.downstream = w;
    const EndRef outlet{v, End::Outlet};
    for (auto& b : m.boundaries)
      if (b.at == outlet) b.at.vessel = w;
    for (auto& j : m.junctions)
      for (auto& e : j.ends)
        if (e == outlet) e.vessel = w;
    for (auto& b : m.beds)
      if (b.artery == v) b.artery = w;
    if (m.heart)
      for (int& c : m.heart->venaeCavae)
        if (c == v) c = w;
    for (auto& p : m.probes)
      if (p.vessel == v && p.x > xs) p.vessel = w, p.x -= xs;
    // A clinical site keeps its place in the body: the outlet is now the distal segment's, and the
    // midpoint that of the segment holding the vessel's middle.
    for (auto& [name, c] : m.clinicalSites)
      if (c.vessel == v && (c.site == 2 || (c.site == 1 && st.position < 0.5))) c.vessel = w;
  }
}

/// Something must move the blood: the heart, a prescribed flow or pressure, a Windkessel's
/// outflow pressure. A model without any is at rest for ever; asking it for a periodic state
/// (run.period_s) is an error, a fixed-length run of it a warning (a rest-state check is legal).
void checkDriven(const Model& m, Diagnostics& d) {
  if (m.heart) return;
  for (const auto& b : m.boundaries) {
    if (b.kind == BoundarySpec::Kind::Pressure) return;
    if (b.kind == BoundarySpec::Kind::Windkessel3 && b.Pout != 0.0) return;
    if (b.kind == BoundarySpec::Kind::Flow && !(b.signal.kind() == Waveform::Kind::Constant && b.signal(0.0) == 0.0))
      return;
  }
  bool moving = false;
  for (const auto& v : m.vessels) moving = moving || v.initialFlow != 0.0;
  const std::string msg =
      fmt::format("nothing drives the flow: no heart, no prescribed flow or pressure, no Windkessel outflow pressure{}",
                  moving ? " (the initial flows only decay)" : " (the model stays at rest)");
  if (m.run.period)
    d.error("/run/period_s", msg + "; a periodic run of it cannot mean anything");
  else
    d.warnings.push_back({"/boundaries", msg});
}

/// The checks a command-line override can invalidate (docs: ModelLoader.hpp, checkRunSettings).
void checkRunSettingsInto(const Model& m, Diagnostics& d) {
  const double dtc = m.numerics.couplingDt;
  const double k = m.run.outputInterval / dtc;
  if (std::abs(k - std::round(k)) > 1e-9 * k || std::round(k) < 1)
    d.error("/run/output_interval_s", fmt::format("output_interval_s = {:g} s must be a whole multiple of "
                                                  "numerics.coupling_dt_s = {:g} s",
                                                  m.run.outputInterval, dtc));
  if (m.run.csvInterval > 0) {
    const double c = m.run.csvInterval / m.run.outputInterval;
    if (std::abs(c - std::round(c)) > 1e-9 * c || std::round(c) < 1)
      d.error("/run/csv_interval_s", fmt::format("csv_interval_s = {:g} s must be a whole multiple of "
                                                 "run.output_interval_s = {:g} s",
                                                 m.run.csvInterval, m.run.outputInterval));
  }
  if (m.numerics.timeStep) {
    const double n = dtc / *m.numerics.timeStep;
    if (std::abs(n - std::round(n)) > 1e-9 * n || std::round(n) < 1)
      d.error("/numerics/time_step_s", fmt::format("time_step_s = {:g} s must divide coupling_dt_s = {:g} s into a "
                                                   "whole number of steps",
                                                   *m.numerics.timeStep, dtc));
  }
  for (std::size_t i = 0; i < m.vessels.size(); ++i) {
    const auto& v = m.vessels[i];
    if (m.numerics.dx > v.length)
      d.error("/numerics/dx", fmt::format("dx = {:g} m is longer than vessel '{}' ({:g} m): the grid cannot resolve it "
                                          "(check the units block; dx is in its length unit)",
                                          m.numerics.dx, v.id, v.length));
    if (v.length < m.numerics.minCells * 1e-6)
      d.error(
          fmt::format("/vessels/{}/length", i),
          fmt::format("vessel '{}': length {:g} m is too short to hold {} cells", v.id, v.length, m.numerics.minCells));
  }
  if (m.run.period) {
    const double T = *m.run.period, n = T / dtc;
    if (!(n >= 10))
      d.error(
          "/run/period_s",
          fmt::format("period_s = {:g} s holds {:g} coupling steps of {:g} s: a cycle needs at least 10", T, n, dtc));
    else if (std::abs(n - std::round(n)) > 1e-9 * n)
      d.error("/run/period_s",
              fmt::format("period_s = {:g} s is {:.4f} coupling steps of {:g} s: a cycle must be a whole "
                          "number of them (e.g. {:g} or {:g} s), or every cycle is cut at a different "
                          "phase and the run never becomes periodic",
                          T, n, dtc, std::floor(n) * dtc, std::ceil(n) * dtc));
    for (std::size_t i = 0; i < m.boundaries.size(); ++i) {
      const auto& b = m.boundaries[i];
      const bool signal = b.kind == BoundarySpec::Kind::Flow || b.kind == BoundarySpec::Kind::Pressure;
      const double Tw = signal ? b.signal.period() : 0.0;
      if (Tw <= 0) continue;
      const double k = T / Tw;
      if (std::round(k) < 1 || std::abs(k - std::round(k)) > 1e-9 * k)
        d.error(fmt::format("/boundaries/{}", i),
                fmt::format("boundary at vessel '{}' {}: its waveform repeats every {:g} s, which does not divide "
                            "run.period_s = {:g} s: the run can have no periodic state",
                            m.vessels[b.at.vessel].id, endName(b.at.end), Tw, T));
    }
  }
  if (!(m.run.duration >= dtc))
    d.error("/run/duration_s", fmt::format("run duration = {:g} s is shorter than one coupling step ({:g} s): nothing "
                                           "would be computed",
                                           m.run.duration, dtc));
  // The grid asked for is the grid that runs: never a silently coarser one.
  double nodes = 0;
  for (std::size_t i = 0; i < m.vessels.size(); ++i) {
    const auto& v = m.vessels[i];
    const double cells = std::max<double>(m.numerics.minCells, std::ceil(v.length / m.numerics.dx - 1e-9));
    nodes += cells + 1;
    if (!(cells <= kMaxCellsPerVessel))
      d.error(
          fmt::format("/vessels/{}/length", i),
          fmt::format("vessel '{}': {:g} m at dx = {:g} m needs {:.3g} cells, more than the limit of {:g} per vessel "
                      "(check the length and the units block)",
                      v.id, v.length, m.numerics.dx, cells, kMaxCellsPerVessel));
  }
  if (!(nodes <= kMaxGridNodes))
    d.error("/numerics/dx", fmt::format("dx = {:g} m makes a grid of {:.3g} nodes, more than the limit of {:g} "
                                        "(about {:.0f} MB of state; the built-in body has 15,000 at 1 mm)",
                                        m.numerics.dx, nodes, kMaxGridNodes, nodes * 150 / 1e6));
}

/// Topology: every vessel end attached exactly once.
void checkAttachments(const Model& m, Diagnostics& d) {
  const Topology topo(m);
  for (std::size_t v = 0; v < m.vessels.size(); ++v) {
    for (End e : {End::Inlet, End::Outlet}) {
      const auto& claims = topo.claims(int(v), e);
      const std::string who = fmt::format("vessel '{}' ({})", m.vessels[v].id, m.vessels[v].name);
      if (claims.empty()) {
        d.error(fmt::format("/vessels/{}", v), fmt::format("{}: its {} is not attached to anything (dangling end); "
                                                           "attach it to a junction or a boundary",
                                                           who, endName(e)));
      } else if (claims.size() > 1) {
        std::vector<std::string> users;
        for (const auto& c : claims) users.push_back(topo.describe(c));
        d.error(fmt::format("/vessels/{}", v),
                fmt::format("{}: its {} is attached {} times ({})", who, endName(e), claims.size(), Obj::join(users)));
      }
    }
  }
}

}  // namespace

void checkRunSettings(const Model& m) {
  Diagnostics d;
  checkRunSettingsInto(m, d);
  if (!d.issues.empty()) throw ModelError(m.file, d.issues);
}

void applyRunOverrides(Model& m, const RunOverrides& o) {
  Diagnostics d;  // SI units, the table's ranges: an option is not covered by a file's widening
  auto judged = [&](const char* option, const char* quantity, const std::optional<double>& v) {
    if (v) d.judge(option, "", quantity, *v);
  };
  judged("--dx", "grid_spacing", o.dx);
  judged("--duration", "duration", o.duration);
  // (Non-finite values are already refused as absurd.)
  if (o.dx && std::isfinite(*o.dx) && !(*o.dx > 0)) d.error("--dx", fmt::format("--dx = {:g} m must be > 0", *o.dx));
  if (o.duration && std::isfinite(*o.duration) && !(*o.duration > 0))
    d.error("--duration", fmt::format("--duration = {:g} s must be > 0", *o.duration));
  const Bounds cfl = elementKind("numerics")["cfl"].bounds, cycles = elementKind("run")["cycles"].bounds;
  if (o.cfl && !cfl.contains(*o.cfl)) d.error("--cfl", fmt::format("--cfl = {:g} must be {}", *o.cfl, cfl.text()));
  if (o.tolerance && !(*o.tolerance > 0 && *o.tolerance < 1e3))
    d.error("--tol", fmt::format("--tol = {:g} must be > 0 (and finite): the cycle-to-cycle change J is a relative "
                                 "measure, the paper stops at 0.05",
                                 *o.tolerance));
  if (o.cycles && !cycles.contains(*o.cycles))
    d.error("--cycles", fmt::format("--cycles = {} must be {}", *o.cycles, cycles.text()));
  if (!d.issues.empty()) throw ModelError(m.file, d.issues);
  if (o.dx) m.numerics.dx = *o.dx;
  if (o.cfl) m.numerics.cfl = *o.cfl;
  if (o.duration) m.run.duration = *o.duration;
  if (o.tolerance) m.run.tolerance = *o.tolerance;
  if (o.cycles) m.run.cycles = *o.cycles;
  if (o.timeStepping) m.numerics.timeStepping = *o.timeStepping;
  checkRunSettingsInto(m, d);
  // A setting the command line gave is named by its option, not by the file's path.
  for (auto& i : d.issues) {
    if (o.duration && i.path == "/run/duration_s")
      i.path = "--duration";
    else if (o.dx && i.path == "/numerics/dx")
      i.path = "--dx";
    else if (o.dx && i.path.rfind("/vessels/", 0) == 0)
      i.message += " (dx from --dx)";
  }
  if (!d.issues.empty()) throw ModelError(m.file, d.issues);
  m.warnings.insert(m.warnings.end(), d.warnings.begin(), d.warnings.end());
}

void throwIfWarnings(const Model& m) {
  if (m.warnings.empty()) return;
  std::vector<ModelIssue> issues = m.warnings;
  for (auto& i : issues) i.message += " (--strict makes this an error)";
  throw ModelError(m.file, issues);
}

std::string formatWarnings(const Model& m) {
  if (m.warnings.empty()) return {};
  std::string s = fmt::format("{}: {} warning{}", m.file, m.warnings.size(), m.warnings.size() == 1 ? "" : "s");
  for (const auto& w : m.warnings)
    s += fmt::format("\n  warning: {}: {}: {}", m.file, w.path.empty() ? "/" : w.path, w.message);
  return s;
}

ModelError::ModelError(std::string file, std::vector<ModelIssue> issues)
    : std::runtime_error(formatIssues(file, issues)), file_(std::move(file)), issues_(std::move(issues)) {}

json parseJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ModelError(path, {{"", "cannot open the model file (does it exist and is it readable?)"}});
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // Translate the byte offset into line:column for the user.
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n')
        ++line, col = 1;
      else
        ++col;
    }
    throw ModelError(path, {{"", fmt::format("malformed JSON at line {}, column {}: {}", line, col, e.what())}});
  } catch (const json::exception& e) {  // e.g. a number too large for a double (1e999)
    throw ModelError(path, {{"", fmt::format("unreadable JSON: {}", e.what())}});
  }
}

Model loadModel(const json& doc, const std::string& file) { return loadModel(doc, file, nullptr); }

Model loadModel(const json& doc, const std::string& file, std::map<std::string, std::string>* keyUnits) {
  Diagnostics d;
  d.keyUnits = keyUnits;
  Model m;
  m.file = file;
  Obj root(doc, "", "", d);
  if (!root.ok()) throw ModelError(file, d.issues);
  root.integer("hemoloop_model", false, 1, 1);
  m.name = root.string("name", false).value_or(std::filesystem::path(file).stem().string());
  m.description = root.string("description", false).value_or("");
  if (const json* md = root.get("metadata", false, "an object")) m.metadata = *md;
  const Units u = readUnits(root, d);
  d.units = u;
  if (const json* pj = root.object("plausibility", false)) d.policy = readPlausibilityPolicy(*pj, d);

  if (const json* b = root.object("blood", false)) {
    Obj o(*b, "/blood", "blood", d);
    const Values x = readParameters(o, elementKind("blood"), u);
    o.finish();
    m.blood.density = x.numberOr("density_kg_m3");
    m.blood.viscosity = x.numberOr("viscosity_Pa_s");
  }
  if (const json* n = root.object("numerics", false)) {
    Obj o(*n, "/numerics", "numerics", d);
    const Values x = readParameters(o, elementKind("numerics"), u);
    o.finish();
    m.numerics.dx = x.numberOr("dx");
    m.numerics.minCells = int(x.numberOr("min_cells"));
    m.numerics.cfl = x.numberOr("cfl");
    m.numerics.couplingDt = x.numberOr("coupling_dt_s");
    m.numerics.timeStep = x.number("time_step_s");
    if (const auto& s = x.string("junction_pressure"))
      m.numerics.junctionPressure = *s == "total"    ? Numerics::JunctionPressure::Total
                                    : *s == "static" ? Numerics::JunctionPressure::Static
                                                     : Numerics::JunctionPressure::OpenBF;
    if (const auto& s = x.string("time_stepping"))
      m.numerics.timeStepping = *s == "local" ? Numerics::TimeStepping::Local : Numerics::TimeStepping::Global;
    if (const auto& s = x.string("riemann_invariant"))
      m.numerics.invariant = *s == "paper" ? physics::InvariantMode::Paper : physics::InvariantMode::Exact;
  }
  if (const json* r = root.object("run", false)) {
    Obj o(*r, "/run", "run", d);
    const Values x = readParameters(o, elementKind("run"), u);
    o.finish();
    m.run.duration = x.numberOr("duration_s");
    m.run.period = x.number("period_s");
    if (const auto& c = x.number("cycles")) m.run.cycles = int(*c);
    m.run.tolerance = x.numberOr("tolerance");
    m.run.outputInterval = x.numberOr("output_interval_s");
    if (const auto& c = x.number("csv_interval_s")) m.run.csvInterval = *c;
    m.run.transportDuration = x.numberOr("transport_duration_s");
  }
  if (const json* vs = root.array("vessels", true)) {
    if (vs->empty()) d.error("/vessels", "the model has no vessels");
    for (std::size_t i = 0; i < vs->size(); ++i) readVessel((*vs)[i], i, u, m, d);
  }
  if (const json* bs = root.array("boundaries", false))
    for (std::size_t i = 0; i < bs->size(); ++i) readBoundary((*bs)[i], i, u, m, d);
  if (const json* js = root.array("junctions", false))
    for (std::size_t i = 0; i < js->size(); ++i) readJunction((*js)[i], i, m, d);
  if (const json* bs = root.array("beds", false))
    for (std::size_t i = 0; i < bs->size(); ++i) readBed((*bs)[i], i, u, m, d);
  if (const json* lj = root.object("layout", false)) m.layout = *lj;
  if (const json* hj = root.object("heart", false)) readHeart(*hj, u, m, d);
  if (const json* ps = root.array("probes", false))
    for (std::size_t i = 0; i < ps->size(); ++i) readProbe((*ps)[i], i, u, m, d);
  if (const json* cs = root.object("clinical_sites", false)) readClinicalSites(*cs, m, d);
  if (const json* ss = root.array("stenoses", false))
    for (std::size_t i = 0; i < ss->size(); ++i) readStenosis((*ss)[i], i, u, m, d);
  if (const json* sj = root.array("solutes", false)) m.solutes = readSolutes(*sj, m, d.issues);
  if (const json* mj = root.array("metabolism", false)) m.metabolism = readMetabolism(*mj, m, d.issues);
  root.finish();
  if (d.issues.empty()) splitAtStenoses(m, d);

  // Cross-checks, once every part has been read.
  if (d.issues.empty()) checkAttachments(m, d);
  if (d.issues.empty()) checkConnected(m, d);
  checkHeartTiming(m, d);
  if (d.issues.empty()) checkDriven(m, d);
  checkRunSettingsInto(m, d);
  m.warnings = std::move(d.warnings);
  if (!d.issues.empty()) throw ModelError(file, d.issues);
  return m;
}

Model loadModelFile(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") return loadModel(importOpenBF(path), path);  // openBF model
  return loadModel(parseJsonFile(path), path);
}

}  // namespace hemoloop::model
