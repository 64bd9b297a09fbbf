#include "model/Overrides.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>

#include "model/DidYouMean.hpp"
#include "model/HeartRate.hpp"
#include "model/ModelLoader.hpp"
#include "model/OpenBFImporter.hpp"
#include "model/Plausibility.hpp"

namespace hemoloop::model {

using nlohmann::json;

namespace {

/// What names an added element: a probe its "name" (its column in probes.csv), the others "id".
const char* addedKey(const std::string& array) { return array == "probes" ? "name" : "id"; }

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

/// One segment of a path: "vessels", "*", "34", "*[law=artery]".
struct Segment {
  std::string base;  ///< "" or "*" match everything
  std::vector<std::pair<std::string, std::string>> selectors;
  std::string text;
  bool wildcard() const { return base.empty() || base == "*"; }
};

/// Splits at '/' outside brackets; throws OverrideSyntaxError for empty segments and unbalanced
/// brackets.
std::vector<Segment> parsePath(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  int depth = 0;
  std::string p = path;
  if (!p.empty() && p[0] == '/') p.erase(0, 1);  // "/vessels/..." as a JSON pointer would write it
  for (char c : p) {
    if (c == '[') ++depth;
    if (c == ']') --depth;
    if (depth < 0 || depth > 1) throw OverrideSyntaxError(fmt::format("path '{}': unbalanced [ ]", path));
    if (c == '/' && depth == 0)
      parts.push_back(cur), cur.clear();
    else
      cur += c;
  }
  if (depth != 0) throw OverrideSyntaxError(fmt::format("path '{}': unbalanced [ ]", path));
  parts.push_back(cur);
  std::vector<Segment> out;
  for (const auto& part : parts) {
    if (trim(part).empty())
      throw OverrideSyntaxError(fmt::format("path '{}': empty segment (two '/' in a row, or one at the end)", path));
    Segment s;
    s.text = part;
    const auto open = part.find('[');
    s.base = part.substr(0, open);
    for (std::size_t at = open; at != std::string::npos && at < part.size();) {
      if (part[at] != '[') throw OverrideSyntaxError(fmt::format("path '{}': '{}': text after ']'", path, part));
      const auto close = part.find(']', at);
      const std::string sel = part.substr(at + 1, close - at - 1);
      const auto eq = sel.find('=');
      if (eq == std::string::npos || trim(sel.substr(0, eq)).empty())
        throw OverrideSyntaxError(fmt::format("path '{}': selector '[{}]' must be [key=value]", path, sel));
      s.selectors.emplace_back(trim(sel.substr(0, eq)), trim(sel.substr(eq + 1)));
      at = close + 1;
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::string escapePointer(const std::string& key) {
  std::string s;
  for (char c : key) s += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
  return s;
}

std::string textOf(const json& j) {
  if (j.is_string()) return j.get<std::string>();
  if (j.is_number_integer()) return std::to_string(j.get<long long>());
  return j.dump();
}
std::string labelKey(const json& e, const char* key) {
  if (!e.is_object()) return "";
  const auto it = e.find(key);
  if (it == e.end() || !(it->is_string() || it->is_number_integer())) return "";
  return textOf(*it);
}

bool selectorMatches(const json& v, const std::string& want) {
  if (v.is_string()) return v.get<std::string>() == want;
  if (v.is_number()) {
    char* end = nullptr;
    const double x = std::strtod(want.c_str(), &end);
    return end != want.c_str() && *end == '\0' && x == v.get<double>();
  }
  return v.dump() == want;
}

std::string listed(const std::set<std::string>& names) {
  if (names.empty() || names.size() > 20) return "";
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return " (there: " + s + ")";
}

/// heart/heart_rate_bpm: not a key of the file, but the period and the activation timing it
/// sets (model/HeartRate.hpp).
constexpr const char* kHeartRateKey = "heart_rate_bpm";
bool isHeartRatePath(const std::string& path) {
  return path == "heart/heart_rate_bpm" || path == "/heart/heart_rate_bpm";
}

struct Node {
  json* j;
  std::string pointer, shown;
};

/// The values a path names. Throws std::runtime_error saying which segment failed and why.
std::vector<Node> resolve(json& doc, const std::string& path) {
  const auto segments = parsePath(path);
  std::vector<Node> current = {{&doc, "", ""}};
  for (const auto& seg : segments) {
    std::vector<Node> next;
    std::set<std::string> options, selectorKeys, selectorValues;
    bool descendable = false, baseMatched = false, inArray = false;
    std::vector<Node> candidates;
    for (const Node& n : current) {
      const std::string prefix = n.shown.empty() ? "" : n.shown + "/";
      if (n.j->is_array()) {
        descendable = inArray = true;
        bool byId = false;
        for (const auto& e : *n.j) byId = byId || (!seg.wildcard() && labelKey(e, "id") == seg.base);
        for (std::size_t i = 0; i < n.j->size(); ++i) {
          json& e = (*n.j)[i];
          const std::string id = labelKey(e, "id"), name = labelKey(e, "name");
          if (!id.empty()) options.insert(id);
          if (!name.empty()) options.insert(name);
          const bool match = seg.wildcard() || (byId ? id == seg.base : name == seg.base);
          if (!match) continue;
          const std::string label = !id.empty() ? id : !name.empty() ? name : fmt::format("#{}", i);
          candidates.push_back({&e, fmt::format("{}/{}", n.pointer, i), prefix + label});
        }
      } else if (n.j->is_object()) {
        descendable = true;
        if (n.pointer == "/heart") options.insert(kHeartRateKey);  // the virtual key (model/HeartRate.hpp)
        for (auto it = n.j->begin(); it != n.j->end(); ++it) {
          if (it.key().empty() || it.key()[0] == '_') continue;  // comments are not the model
          options.insert(it.key());
          if (seg.wildcard() || it.key() == seg.base)
            candidates.push_back({&it.value(), n.pointer + "/" + escapePointer(it.key()), prefix + it.key()});
        }
      }
    }
    baseMatched = !candidates.empty();
    for (Node& c : candidates) {
      bool keep = true;
      for (const auto& [k, v] : seg.selectors) {
        const auto it = c.j->is_object() ? c.j->find(k) : c.j->end();
        if (!c.j->is_object() || it == c.j->end()) {
          keep = false;
          continue;
        }
        selectorKeys.insert(k);
        selectorValues.insert(textOf(*it));
        keep = keep && selectorMatches(*it, v);
      }
      if (keep) next.push_back(std::move(c));
    }
    if (next.empty()) {
      std::string where = current.size() == 1 ? (current[0].shown.empty() ? "the model" : "'" + current[0].shown + "'")
                                              : fmt::format("the {} elements matched so far", current.size());
      if (!descendable)
        throw std::runtime_error(fmt::format("segment '{}': {} is a value ({}), it has nothing under it", seg.text,
                                             where, current[0].j->dump()));
      if (!baseMatched && !seg.wildcard()) {
        const std::vector<std::string> opts(options.begin(), options.end());
        throw std::runtime_error(fmt::format("segment '{}': {} has no {} '{}'{}{}", seg.text, where,
                                             inArray ? "element with id or name" : "key", seg.base,
                                             didYouMean(seg.base, opts), listed(options)));
      }
      if (!baseMatched)
        throw std::runtime_error(fmt::format("segment '{}': '*' matches nothing: {} is empty", seg.text, where));
      // The selectors removed every candidate: name the key or the value that is not there.
      for (const auto& [k, v] : seg.selectors) {
        if (!selectorKeys.count(k)) {
          std::set<std::string> keys;
          for (const Node& n : current)
            for (const json& e : *n.j)
              if (e.is_object())
                for (auto it = e.begin(); it != e.end(); ++it)
                  if (!it.key().empty() && it.key()[0] != '_') keys.insert(it.key());
          const std::vector<std::string> ks(keys.begin(), keys.end());
          throw std::runtime_error(
              fmt::format("segment '{}': selector [{}={}] matches nothing: no element of {} has a key '{}'{}", seg.text,
                          k, v, where, k, didYouMean(k, ks)));
        }
      }
      const std::vector<std::string> vals(selectorValues.begin(), selectorValues.end());
      std::string v = seg.selectors.empty() ? "" : seg.selectors.back().second;
      throw std::runtime_error(fmt::format("segment '{}': the selector matches nothing under {}{}{}", seg.text, where,
                                           seg.selectors.size() == 1 ? didYouMean(v, vals) : "",
                                           seg.selectors.size() == 1 ? listed(selectorValues) : ""));
    }
    current = std::move(next);
  }
  for (const Node& n : current)
    if (n.j->is_object() || n.j->is_array()) {
      std::set<std::string> keys;
      if (n.j->is_object())
        for (auto it = n.j->begin(); it != n.j->end(); ++it)
          if (!it.key().empty() && it.key()[0] != '_') keys.insert(it.key());
      throw std::runtime_error(fmt::format("'{}' is {}, not a value: the path must end at a number or a text{}",
                                           n.shown, n.j->is_object() ? "an object" : "an array", listed(keys)));
    }
  return current;
}

/// Integers stay integers (run/cycles, numerics/min_cells): the loader refuses 50.0 there.
json numberLike(const json& old, double x) {
  if (old.is_number_integer() && std::floor(x) == x && std::abs(x) < 9e15) return static_cast<long long>(x);
  return x;
}

/// The command line's and the Python module's overrides are written as --set/--scale: no origin
/// is added to them in messages (a scenario's are: its file).
bool directOrigin(const std::string& origin) { return origin == "command line" || origin == "python"; }
std::string originSuffix(const OverrideOp& op) { return directOrigin(op.origin) ? "" : " (" + op.origin + ")"; }

double periodOf(const json& doc) {
  const json* run = doc.contains("run") ? &doc["run"] : nullptr;
  if (!doc.contains("heart") || !doc["heart"].is_object())
    throw std::runtime_error("the model has no heart: heart/heart_rate_bpm needs one");
  if (!run || !run->is_object() || !run->contains("period_s") || !(*run)["period_s"].is_number())
    throw std::runtime_error("the model has no run/period_s to take the heart rate from");
  return (*run)["period_s"].get<double>();
}

/// Sets the period and the activation timing for the heart rate `op` asks for (model/HeartRate.hpp).
std::vector<AppliedOverride> setHeartRate(json& doc, const OverrideOp& op) {
  const double T0 = periodOf(doc), hr0 = 60.0 / T0;
  json& act = doc["heart"]["activation"];
  const char* keys[6] = {"t_ac_s", "tau_acp_s", "t_ar_s", "tau_arp_s", "tau_vcp_s", "tau_vrp_s"};
  for (const char* k : keys)
    if (!act.is_object() || !act.contains(k) || !act[k].is_number())
      throw std::runtime_error(
          fmt::format("heart/activation/{} is missing or not a number: the heart rate rescales it", k));
  double hr = 0;
  if (op.kind == OverrideOp::Kind::Scale) {
    hr = hr0 * op.value.get<double>();
  } else {
    if (!op.value.is_number())
      throw std::runtime_error(
          fmt::format("'{}' is a number [bpm]; {} is not", "heart/heart_rate_bpm", op.value.dump()));
    hr = op.value.get<double>();
    if (!op.unit.empty()) {
      const ParsedUnit given = parseUnit(op.unit), bpm = parseUnit("bpm");
      if (!(given.dimension == bpm.dimension))
        throw std::runtime_error(fmt::format("'heart/heart_rate_bpm': {} is {}, but a heart rate is a frequency (bpm)",
                                             op.unit, dimensionName(given.dimension)));
      hr = hr * given.toSI / bpm.toSI;
    }
  }
  if (!(hr >= kMinHeartRateBpm && hr <= kMaxHeartRateBpm))
    throw std::runtime_error(
        fmt::format("'heart/heart_rate_bpm': {:g} bpm is outside {:g} to {:g} bpm, where the activation "
                    "timing law (Weissler 1968, model/HeartRate.hpp) is used",
                    hr, kMinHeartRateBpm, kMaxHeartRateBpm));
  // A cycle must be a whole number of coupling steps (the loader's check): the nearest one.
  double dtc = Numerics{}.couplingDt;
  if (doc.contains("numerics") && doc["numerics"].is_object() && doc["numerics"].contains("coupling_dt_s") &&
      doc["numerics"]["coupling_dt_s"].is_number())
    dtc = doc["numerics"]["coupling_dt_s"].get<double>();
  const double steps = std::max(1.0, std::round(60.0 / hr / dtc)), T1 = steps * dtc;
  ActivationTimes ref{act["t_ac_s"].get<double>(),    act["tau_acp_s"].get<double>(), act["t_ar_s"].get<double>(),
                      act["tau_arp_s"].get<double>(), act["tau_vcp_s"].get<double>(), act["tau_vrp_s"].get<double>()};
  const ActivationTimes t = activationAtPeriod(ref, T0, T1);
  const double values[6] = {t.tAc, t.tauAcp, t.tAr, t.tauArp, t.tauVcp, t.tauVrp};
  std::vector<AppliedOverride> out;
  out.push_back({op.origin, op.text, "heart/heart_rate_bpm", "/heart/heart_rate_bpm", hr0, 60.0 / T1, "bpm"});
  out.push_back({op.origin, op.text, "run/period_s", "/run/period_s", doc["run"]["period_s"], T1, "s"});
  doc["run"]["period_s"] = T1;
  for (int k = 0; k < 6; ++k) {
    out.push_back({op.origin, op.text, std::string("heart/activation/") + keys[k],
                   std::string("/heart/activation/") + keys[k], act[keys[k]], values[k], "s"});
    act[keys[k]] = values[k];
  }
  return out;
}

/// One added element's number written as text with a unit ("1 cm", "10mm"): the number in the
/// file's unit of that key (`keyUnit`, "" for a pure number). Throws std::runtime_error.
double addedNumber(const std::string& key, const std::string& text, const std::string& keyUnit) {
  const std::string t = trim(text);
  char* end = nullptr;
  const double x = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || std::isalpha(static_cast<unsigned char>(t[0])) || !std::isfinite(x))
    throw std::runtime_error(fmt::format("'{}' is a number{}; \"{}\" is not (a number, or a text such as \"1 {}\")",
                                         key, keyUnit.empty() ? "" : " [" + keyUnit + "]", text,
                                         keyUnit.empty() ? "cm" : keyUnit));
  const std::string unit = trim(end);
  if (unit.empty()) return x;
  ParsedUnit given, want;
  try {
    given = parseUnit(unit);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(fmt::format("'{}': {}", key, e.what()));
  }
  want = parseUnit(keyUnit);
  if (!(given.dimension == want.dimension))
    throw std::runtime_error(fmt::format("'{}': {} is {}, but this key is {}{}", key, unit,
                                         dimensionName(given.dimension), dimensionName(want.dimension),
                                         keyUnit.empty() ? "" : fmt::format(" (in {} in this file)", keyUnit)));
  return std::abs(given.toSI / want.toSI - 1.0) > 1e-12 ? x * given.toSI / want.toSI : x;
}

/// Appends the element of an add operation to its array (created where the model has none) and
/// returns the change. A number given as text with a unit is converted to the file's unit of its
/// key, which the loader names: it reads the document with the element once (its verdict on the
/// element comes later, from the load of the changed model, and names this add). `keyUnits`
/// receives the element's keys, for set operations that follow with a unit.
AppliedOverride addElement(json& doc, const std::string& file, const OverrideOp& op,
                           std::map<std::string, std::string>& keyUnits) {
  const OverrideOp checked = addOperation(op.path, op.value, op.origin);  // the array and the id
  if (!doc.is_object()) throw std::runtime_error("the model is not a JSON object");
  if (!doc.contains(op.path)) doc[op.path] = json::array();
  json& array = doc[op.path];
  if (!array.is_array())
    throw std::runtime_error(fmt::format("the model's '{}' is {}, not an array", op.path, array.dump()));
  const std::string pointer = fmt::format("/{}/{}", escapePointer(op.path), array.size());
  array.push_back(op.value);
  std::map<std::string, std::string> units;
  try {
    loadModel(doc, file, &units);
  } catch (const std::exception&) {
    // Only the units are wanted here; the errors come again from the load that judges the model.
  }
  json element = op.value;
  try {
    for (auto it = element.begin(); it != element.end(); ++it) {
      const auto u = units.find(pointer + "/" + escapePointer(it.key()));
      if (u != units.end() && it.value().is_string()) {
        const double x = addedNumber(it.key(), it.value().get<std::string>(), u->second);
        it.value() = x;
      }
    }
  } catch (...) {
    array.erase(array.size() - 1);
    throw;
  }
  array.back() = element;
  for (const auto& [k, v] : units)
    if (k.rfind(pointer + "/", 0) == 0) keyUnits[k] = v;
  const std::string id = labelKey(element, addedKey(op.path));
  return {op.origin, checked.text, op.path + "/" + id, pointer, json(), element, ""};
}

std::vector<AppliedOverride> applyWith(json& doc, const std::string& file, const std::vector<OverrideOp>& ops,
                                       std::map<std::string, std::string> keyUnits) {
  std::vector<AppliedOverride> applied;
  std::vector<ModelIssue> issues;
  for (const auto& op : ops) {
    const std::string who = op.text + originSuffix(op);
    if (op.kind == OverrideOp::Kind::Add) {
      try {
        applied.push_back(addElement(doc, file, op, keyUnits));
      } catch (const std::exception& e) {
        issues.push_back({who, e.what()});
      }
      continue;
    }
    if (isHeartRatePath(op.path)) {
      try {
        const auto changes = setHeartRate(doc, op);
        for (auto a : changes) applied.push_back(std::move(a));
      } catch (const std::exception& e) {
        issues.push_back({who, e.what()});
      }
      continue;
    }
    std::vector<Node> leaves;
    try {
      leaves = resolve(doc, op.path);
    } catch (const std::exception& e) {
      issues.push_back({who, e.what()});
      continue;
    }
    for (const Node& leaf : leaves) {
      const auto unitIt = keyUnits.find(leaf.pointer);
      const std::string keyUnit = unitIt == keyUnits.end() ? "" : unitIt->second;
      json& v = *leaf.j;
      json updated;
      auto refuse = [&](const std::string& why) { issues.push_back({who, fmt::format("'{}': {}", leaf.shown, why)}); };
      if (op.kind == OverrideOp::Kind::Scale) {
        if (!v.is_number()) {
          refuse(fmt::format("is {}, not a number: only numbers can be scaled", v.dump()));
          continue;
        }
        updated = numberLike(v, v.get<double>() * op.value.get<double>());
      } else if (v.is_number()) {
        if (!op.value.is_number()) {
          refuse(fmt::format("is a number{}; {} is not", keyUnit.empty() ? "" : " [" + keyUnit + "]", op.value.dump()));
          continue;
        }
        double x = op.value.get<double>();
        if (!op.unit.empty()) {
          if (unitIt == keyUnits.end()) {
            refuse(
                fmt::format("the model file has no unit for this key that hemoloop knows: give {:g} without a unit, in "
                            "the file's units",
                            x));
            continue;
          }
          const ParsedUnit given = parseUnit(op.unit), want = parseUnit(keyUnit);
          if (!(given.dimension == want.dimension)) {
            refuse(fmt::format("{} is {}, but this key is {}{}", op.unit, dimensionName(given.dimension),
                               dimensionName(want.dimension),
                               keyUnit.empty() ? "" : fmt::format(" (in {} in this file)", keyUnit)));
            continue;
          }
          // The file's own unit (or one equal to it but for round-off: ml and cm^3) leaves the
          // number as typed, so that the result is bit-identical to editing the file.
          if (std::abs(given.toSI / want.toSI - 1.0) > 1e-12) x = x * given.toSI / want.toSI;
        }
        updated = numberLike(v, x);
      } else if (v.is_boolean()) {
        if (op.value != "true" && op.value != "false" && !op.value.is_boolean()) {
          refuse(fmt::format("is true or false; {} is neither", op.value.dump()));
          continue;
        }
        updated = op.value.is_boolean() ? op.value : json(op.value == "true");
      } else {
        if (!op.value.is_string() || !op.unit.empty()) {
          refuse(fmt::format("is a text ({}); {}{} is not", v.dump(), op.value.dump(), op.unit));
          continue;
        }
        updated = op.value;
      }
      applied.push_back({op.origin, op.text, leaf.shown, leaf.pointer, v, updated, keyUnit});
      v = updated;
    }
  }
  if (!issues.empty()) throw ModelError(file, issues);
  return applied;
}

/// Names the overrides that changed a value an issue is about.
std::string changedBy(const std::string& issuePath, const std::vector<AppliedOverride>& applied) {
  std::vector<std::string> who;
  for (const auto& a : applied) {
    const bool related =
        a.pointer == issuePath || issuePath.rfind(a.pointer + "/", 0) == 0 || a.pointer.rfind(issuePath + "/", 0) == 0;
    const std::string w = a.text + (directOrigin(a.origin) ? "" : " (" + a.origin + ")");
    if (related && std::find(who.begin(), who.end(), w) == who.end()) who.push_back(w);
  }
  if (who.empty()) return "";
  std::string s;
  for (const auto& w : who) s += (s.empty() ? "" : ", ") + w;
  return " [changed by " + s + "]";
}

}  // namespace

OverrideOp parseOverride(OverrideOp::Kind kind, const std::string& text, const std::string& origin) {
  OverrideOp op;
  op.kind = kind;
  op.origin = origin;
  op.text = (kind == OverrideOp::Kind::Set ? "--set " : "--scale ") + text;
  const char* form = kind == OverrideOp::Kind::Set ? "PATH=VALUE[UNIT]" : "PATH=FACTOR";
  // The '=' of PATH=VALUE, not one of a selector [law=artery].
  std::size_t eq = std::string::npos;
  int depth = 0;
  for (std::size_t i = 0; i < text.size() && eq == std::string::npos; ++i) {
    if (text[i] == '[')
      ++depth;
    else if (text[i] == ']')
      --depth;
    else if (text[i] == '=' && depth == 0)
      eq = i;
  }
  if (eq == std::string::npos) throw OverrideSyntaxError(fmt::format("'{}' is not {}: no '='", text, form));
  op.path = trim(text.substr(0, eq));
  const std::string value = trim(text.substr(eq + 1));
  if (op.path.empty()) throw OverrideSyntaxError(fmt::format("'{}' is not {}: no path before '='", text, form));
  if (value.empty()) throw OverrideSyntaxError(fmt::format("'{}' is not {}: no value after '='", text, form));
  parsePath(op.path);
  char* end = nullptr;
  const double x = std::strtod(value.c_str(), &end);
  const bool numeric =
      end != value.c_str() && !std::isalpha(static_cast<unsigned char>(value[0]));  // "inf", "nan" are not numbers here
  if (kind == OverrideOp::Kind::Scale) {
    if (!numeric || !trim(end).empty() || !std::isfinite(x))
      throw OverrideSyntaxError(
          fmt::format("'{}': the factor '{}' must be a plain finite number (a factor has no unit)", text, value));
    op.value = x;
    return op;
  }
  if (!numeric) {
    op.value = value;  // a text key (numerics/time_stepping=local)
    return op;
  }
  if (!std::isfinite(x)) throw OverrideSyntaxError(fmt::format("'{}': {} is not a finite number", text, value));
  op.value = x;
  op.unit = trim(end);
  try {
    parseUnit(op.unit);
  } catch (const std::invalid_argument& e) {
    throw OverrideSyntaxError(fmt::format("'{}': {}", text, e.what()));
  }
  return op;
}

const std::vector<std::pair<std::string, std::string>>& addableArrays() {
  // An element that only narrows or splits what exists: adding a vessel or a bed would need its
  // junctions too, which is a model file's work.
  static const std::vector<std::pair<std::string, std::string>> arrays = {
      {"stenoses", "a narrowing of a vessel, which the loader splits there (docs/model-format.md, \"Stenoses\")"},
      {"solutes", "a substance the blood carries, with its sources and sinks (docs/model-format.md, \"Solutes\")"},
      {"metabolism", "the glucose–insulin model on the beds (docs/model-format.md, \"Metabolism\")"},
      {"probes", "a site probes.csv samples (docs/model-format.md, \"Probes\"), named by its \"name\""}};
  return arrays;
}

OverrideOp addOperation(const std::string& array, const json& element, const std::string& origin) {
  std::vector<std::string> names;
  for (const auto& [name, what] : addableArrays()) names.push_back(name);
  if (std::find(names.begin(), names.end(), array) == names.end()) {
    std::string all;
    for (const auto& [name, what] : addableArrays()) all += (all.empty() ? "" : "; ") + name + ": " + what;
    throw OverrideSyntaxError(
        fmt::format("'{}' cannot be added to{}: an add appends to {}", array, didYouMean(array, names), all));
  }
  if (!element.is_object())
    throw OverrideSyntaxError(fmt::format(
        "an element added to '{}' is a JSON object as the model file writes it, not {}", array, element.dump()));
  const char* key = addedKey(array);
  const auto id = element.find(key);
  if (id == element.end() || !id->is_string() || trim(id->get<std::string>()).empty())
    throw OverrideSyntaxError(
        fmt::format("an element added to '{}' needs a text \"{}\" (overrides and messages name it "
                    "by it), got {}",
                    array, key, element.dump()));
  OverrideOp op;
  op.kind = OverrideOp::Kind::Add;
  op.path = array;
  op.value = element;
  op.origin = origin;
  op.text = fmt::format("add {}/{}", array, id->get<std::string>());
  return op;
}

Scenario readScenario(const std::string& path) {
  const json doc = parseJsonFile(path);
  Scenario sc;
  sc.file = path;
  std::vector<ModelIssue> issues;
  const std::string origin = "scenario " + path;
  if (!doc.is_object()) throw ModelError(path, {{"", "a scenario file must be a JSON object"}});
  for (const char* key : {"description", "source"}) {
    const auto it = doc.find(key);
    if (it == doc.end() || !it->is_string() || trim(it->get<std::string>()).empty())
      issues.push_back(
          {std::string("/") + key, fmt::format("'{}' must be a non-empty text ({})", key,
                                               std::string(key) == "source" ? "the literature the changes come from"
                                                                            : "what the scenario models")});
    else
      (std::string(key) == "source" ? sc.source : sc.description) = it->get<std::string>();
  }
  const std::vector<std::string> topKeys = {"description", "source", "add", "operations"};
  for (auto it = doc.begin(); it != doc.end(); ++it)
    if (!it.key().empty() && it.key()[0] != '_' && std::find(topKeys.begin(), topKeys.end(), it.key()) == topKeys.end())
      issues.push_back({"/" + it.key(), fmt::format("unknown key '{}'{} (keys starting with '_' are comments)",
                                                    it.key(), didYouMean(it.key(), topKeys))});
  // The adds first: the operations may then change what was added.
  const auto add = doc.find("add");
  if (add != doc.end()) {
    if (!add->is_object() || add->empty())
      issues.push_back({"/add", "'add' must be an object {\"stenoses\": [ELEMENT, ...]}: the arrays to append to"});
    else
      for (auto it = add->begin(); it != add->end(); ++it) {
        const std::string at = "/add/" + escapePointer(it.key());
        if (!it.value().is_array() || it.value().empty()) {
          issues.push_back({at, fmt::format("'add/{}' must be a non-empty array of elements", it.key())});
          continue;
        }
        for (std::size_t i = 0; i < it.value().size(); ++i) try {
            sc.operations.push_back(addOperation(it.key(), it.value()[i], origin));
          } catch (const OverrideSyntaxError& e) {
            issues.push_back({fmt::format("{}/{}", at, i), e.what()});
          }
      }
  }
  const auto ops = doc.find("operations");
  if (ops == doc.end() && add != doc.end()) {
    if (!issues.empty()) throw ModelError(path, issues);
    return sc;
  }
  if (ops == doc.end() || !ops->is_array() || ops->empty()) {
    issues.push_back({"/operations",
                      "'operations' must be a non-empty array of {\"set\": PATH, \"value\": V, \"unit\": U} "
                      "and {\"scale\": PATH, \"factor\": F} (it may be left out where 'add' is given)"});
    throw ModelError(path, issues);
  }
  for (std::size_t i = 0; i < ops->size(); ++i) {
    const json& o = (*ops)[i];
    const std::string at = fmt::format("/operations/{}", i);
    if (!o.is_object() || o.contains("set") == o.contains("scale")) {
      issues.push_back(
          {at,
           "an operation is an object with either \"set\" (and \"value\", \"unit\") or \"scale\" (and \"factor\")"});
      continue;
    }
    const bool set = o.contains("set");
    const std::vector<std::string> keys =
        set ? std::vector<std::string>{"set", "value", "unit"} : std::vector<std::string>{"scale", "factor"};
    bool good = true;
    for (auto it = o.begin(); it != o.end(); ++it)
      if (!it.key().empty() && it.key()[0] != '_' && std::find(keys.begin(), keys.end(), it.key()) == keys.end()) {
        issues.push_back({at + "/" + it.key(), fmt::format("unknown key '{}' in a {} operation{}", it.key(),
                                                           set ? "set" : "scale", didYouMean(it.key(), keys))});
        good = false;
      }
    OverrideOp op;
    op.kind = set ? OverrideOp::Kind::Set : OverrideOp::Kind::Scale;
    op.origin = origin;
    const json& p = o[set ? "set" : "scale"];
    if (!p.is_string()) {
      issues.push_back({at, "the path must be a text such as \"vessels/34/radius_in\""});
      continue;
    }
    op.path = p.get<std::string>();
    try {
      parsePath(op.path);
    } catch (const OverrideSyntaxError& e) {
      issues.push_back({at, e.what()});
      good = false;
    }
    if (set) {
      const auto v = o.find("value");
      if (v == o.end() || !(v->is_number() || v->is_string() || v->is_boolean())) {
        issues.push_back({at + "/value", "a set operation needs a \"value\": a number, a text or true/false"});
        continue;
      }
      op.value = *v;
      if (const auto u = o.find("unit"); u != o.end()) {
        if (!u->is_string() || !v->is_number()) {
          issues.push_back({at + "/unit", "\"unit\" is a text, and goes with a number value"});
          continue;
        }
        op.unit = u->get<std::string>();
        try {
          parseUnit(op.unit);
        } catch (const std::invalid_argument& e) {
          issues.push_back({at + "/unit", e.what()});
          good = false;
        }
      }
      op.text = fmt::format("operations[{}]: set {} = {}{}", i, op.path, textOf(op.value),
                            op.unit.empty() ? "" : " " + op.unit);
    } else {
      const auto f = o.find("factor");
      if (f == o.end() || !f->is_number()) {
        issues.push_back({at + "/factor", "a scale operation needs a numeric \"factor\""});
        continue;
      }
      op.value = f->get<double>();
      op.text = fmt::format("operations[{}]: scale {} by {}", i, op.path, f->dump());
    }
    if (good) sc.operations.push_back(std::move(op));
  }
  if (!issues.empty()) throw ModelError(path, issues);
  return sc;
}

std::vector<OverrideOp> scenarioOperations(const std::vector<std::string>& scenarioFiles,
                                           const std::vector<OverrideOp>& overrides, std::vector<Scenario>* read) {
  std::vector<OverrideOp> ops;
  for (const auto& f : scenarioFiles) {
    Scenario sc = readScenario(f);
    ops.insert(ops.end(), sc.operations.begin(), sc.operations.end());
    if (read) read->push_back(std::move(sc));
  }
  ops.insert(ops.end(), overrides.begin(), overrides.end());
  return ops;
}

json operationJson(const OverrideOp& op) {
  const char* kind = op.kind == OverrideOp::Kind::Set ? "set" : op.kind == OverrideOp::Kind::Scale ? "scale" : "add";
  return {{"kind", kind},    {"path", op.path},     {"value", op.value},
          {"unit", op.unit}, {"origin", op.origin}, {"text", op.text}};
}

OverrideOp operationFromJson(const json& j) {
  OverrideOp op;
  const std::string kind = j.at("kind").get<std::string>();
  op.kind = kind == "scale" ? OverrideOp::Kind::Scale : kind == "add" ? OverrideOp::Kind::Add : OverrideOp::Kind::Set;
  op.path = j.at("path").get<std::string>();
  op.value = j.at("value");
  op.unit = j.at("unit").get<std::string>();
  op.origin = j.at("origin").get<std::string>();
  op.text = j.at("text").get<std::string>();
  return op;
}

std::vector<AppliedOverride> applyOverrides(json& doc, const std::string& file, const std::vector<OverrideOp>& ops) {
  std::map<std::string, std::string> keyUnits;
  loadModel(doc, file, &keyUnits);
  return applyWith(doc, file, ops, keyUnits);
}

Model loadModelWithOverrides(const std::string& file, const std::vector<OverrideOp>& ops,
                             std::vector<AppliedOverride>* appliedOut) {
  if (ops.empty()) return loadModelFile(file);
  const std::string ext = std::filesystem::path(file).extension().string();
  json doc = ext == ".yaml" || ext == ".yml" ? importOpenBF(file) : parseJsonFile(file);
  // The file as it is must load: its own errors are the file's, not the overrides'.
  std::map<std::string, std::string> keyUnits;
  loadModel(doc, file, &keyUnits);
  const auto applied = applyWith(doc, file, ops, keyUnits);
  if (appliedOut) *appliedOut = applied;
  Model m;
  try {
    m = loadModel(doc, file);
  } catch (const ModelError& e) {
    std::vector<ModelIssue> issues;
    bool named = false;
    for (const auto& i : e.issues()) {
      const std::string by = changedBy(i.path, applied);
      named = named || !by.empty();
      issues.push_back({i.path, i.message + by});
    }
    if (!named) {
      std::string all;
      for (const auto& a : applied) all += (all.empty() ? "" : ", ") + a.text;
      issues.push_back({"", "the file is valid without the overrides; these made it invalid: " + all});
    }
    throw ModelError(file, issues);
  }
  for (auto& w : m.warnings) w.message += changedBy(w.path, applied);
  return m;
}

json valuesAt(const json& docIn, const std::string& file, const std::string& path) {
  json doc = docIn;  // resolve takes pointers into a document it may not change
  if (isHeartRatePath(path)) {
    try {
      return 60.0 / periodOf(doc);
    } catch (const std::exception& e) {
      throw ModelError(file, {{"heart/heart_rate_bpm", e.what()}});
    }
  }
  std::vector<Node> leaves;
  try {
    leaves = resolve(doc, path);
  } catch (const OverrideSyntaxError&) {
    throw;
  } catch (const std::exception& e) {
    throw ModelError(file, {{path, e.what()}});
  }
  const bool many = path.find('*') != std::string::npos || path.find('[') != std::string::npos;
  if (!many) return *leaves.front().j;
  json out = json::object();
  for (const auto& n : leaves) out[n.shown] = *n.j;
  return out;
}

json overridesJson(const std::vector<AppliedOverride>& applied) {
  json out = json::array();
  for (const auto& a : applied)
    out.push_back({{"origin", a.origin},
                   {"override", a.text},
                   {"path", a.path},
                   {"json_pointer", a.pointer},
                   {"old", a.oldValue},
                   {"new", a.newValue},
                   {"unit", a.unit}});
  return out;
}

}  // namespace hemoloop::model
