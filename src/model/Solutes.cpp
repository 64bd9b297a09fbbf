#include "model/Solutes.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "model/DidYouMean.hpp"

namespace hemoloop::model {

using nlohmann::json;

std::string SoluteSite::describe() const {
  static const char* comps[3] = {"arterioles", "capillaries", "venules"};
  switch (kind) {
    case Kind::Vessel:
      return fmt::format("vessel '{}' at {:g} of its length", id, position);
    case Kind::Bed:
      return fmt::format("bed '{}' {}", id, comps[compartment]);
    case Kind::Chamber:
      return "heart chamber " + id;
    case Kind::Pulmonary:
      return "pulmonary compartment '" + id + "'";
  }
  return id;
}

namespace {

struct Reader {
  const Model& m;
  std::vector<ModelIssue>& issues;
  void error(const std::string& path, std::string msg) { issues.push_back({path, std::move(msg)}); }

  void unknownKeys(const json& o, const std::string& path, const std::set<std::string>& known) {
    std::vector<std::string> names(known.begin(), known.end());
    for (const auto& [k, v] : o.items())
      if (!k.starts_with("_") && !known.count(k))
        error(path + "/" + k, fmt::format("unknown key '{}'{}", k, didYouMean(k, names)));
  }

  /// A finite number in [lo, hi] (hi may be inf), or nullopt with an error.
  std::optional<double> number(const json& o, const std::string& key, const std::string& path, bool required, double lo,
                               double hi, const char* unit, bool loOpen = false) {
    auto it = o.find(key);
    if (it == o.end()) {
      if (required) error(path + "/" + key, fmt::format("missing required key '{}' (a number, {})", key, unit));
      return std::nullopt;
    }
    if (!it->is_number()) {
      error(path + "/" + key, fmt::format("'{}' must be a number ({}), got {}", key, unit, it->dump()));
      return std::nullopt;
    }
    const double x = it->get<double>();
    const bool below = loOpen ? !(x > lo) : !(x >= lo);
    if (!std::isfinite(x) || below || x > hi) {
      error(path + "/" + key,
            fmt::format("'{}' = {:g} {} is outside the accepted range {}{:g}, {}{}", key, x, unit, loOpen ? "(" : "[",
                        lo, std::isinf(hi) ? "∞" : fmt::format("{:g}", hi), std::isinf(hi) ? ")" : "]"));
      return std::nullopt;
    }
    return x;
  }

  /// {"t_s": [...], "values": [...]}: at least two points, times ≥ 0 and increasing, rates
  /// ≥ 0, all finite. Fills the source's table and returns true, or reports every problem.
  bool rateTable(const json& o, const std::string& path, const std::string& rateUnit, SoluteSpec::Source& src) {
    const std::string form = fmt::format(
        "a rate table is {{\"t_s\": [t0, t1, ...], \"values\": [r0, r1, ...]}} (s and {}, piecewise linear, "
        "zero outside [t0, t_last])",
        rateUnit);
    if (!o.is_object()) {
      error(path, form + fmt::format(", got {}", o.dump()));
      return false;
    }
    unknownKeys(o, path, {"t_s", "values"});
    auto numbers = [&](const char* key, std::vector<double>& out) {
      auto it = o.find(key);
      if (it == o.end() || !it->is_array()) {
        error(path + "/" + key, fmt::format("missing or not an array: '{}' ({})", key, form));
        return false;
      }
      bool ok = true;
      for (std::size_t i = 0; i < it->size(); ++i) {
        const json& x = (*it)[i];
        const std::string pi = fmt::format("{}/{}/{}", path, key, i);
        if (!x.is_number()) {
          error(pi, fmt::format("must be a number, got {}", x.dump()));
          ok = false;
          continue;
        }
        const double v = x.get<double>();
        if (!std::isfinite(v) || v < 0) {
          error(pi, fmt::format("{:g} {} is outside the accepted range [0, ∞)", v,
                                std::string(key) == "t_s" ? "s" : rateUnit));
          ok = false;
        }
        out.push_back(v);
      }
      return ok;
    };
    std::vector<double> t, v;
    bool ok = numbers("t_s", t);
    ok = numbers("values", v) && ok;
    if (!ok) return false;
    if (t.size() != v.size() || t.size() < 2) {
      error(path, fmt::format("'t_s' and 'values' must have the same length >= 2 (got {} and {})", t.size(), v.size()));
      return false;
    }
    for (std::size_t i = 1; i < t.size(); ++i)
      if (!(t[i] > t[i - 1])) {
        error(fmt::format("{}/t_s/{}", path, i),
              fmt::format("times must increase: {:g} s after {:g} s", t[i], t[i - 1]));
        return false;
      }
    src.tableTime = std::move(t), src.tableRate = std::move(v);
    return true;
  }

  std::optional<SoluteSite> site(const json& o, const std::string& path) {
    if (!o.is_object()) {
      error(path,
            "a site must be an object: {\"vessel\": id, \"position\": 0–1}, {\"bed\": id, \"compartment\": "
            "arterioles|capillaries|venules}, {\"chamber\": ra|rv|la|lv} or {\"pulmonary\": id}");
      return std::nullopt;
    }
    SoluteSite s;
    int kinds = 0;
    for (const char* k : {"vessel", "bed", "chamber", "pulmonary"}) kinds += o.contains(k);
    if (kinds != 1) {
      error(path, "a site names exactly one of 'vessel', 'bed', 'chamber', 'pulmonary'");
      return std::nullopt;
    }
    auto str = [&](const char* k) -> std::optional<std::string> {
      const auto& v = o.at(k);
      if (!v.is_string()) {
        error(path + "/" + k, fmt::format("'{}' must be a string id, got {}", k, v.dump()));
        return std::nullopt;
      }
      return v.get<std::string>();
    };
    if (o.contains("vessel")) {
      unknownKeys(o, path, {"vessel", "position"});
      auto id = str("vessel");
      if (!id) return std::nullopt;
      std::vector<std::string> ids;
      for (const auto& v : m.vessels) ids.push_back(v.id);
      if (m.vesselIndex(*id) < 0) {
        error(path + "/vessel", fmt::format("no vessel '{}'{}", *id, didYouMean(*id, ids)));
        return std::nullopt;
      }
      s.kind = SoluteSite::Kind::Vessel, s.id = *id;
      if (auto x = number(o, "position", path, false, 0.0, 1.0, "fraction of the vessel's length"))
        s.position = *x;
      else if (o.contains("position"))
        return std::nullopt;
    } else if (o.contains("bed")) {
      unknownKeys(o, path, {"bed", "compartment"});
      auto id = str("bed");
      if (!id) return std::nullopt;
      std::vector<std::string> ids;
      for (const auto& b : m.beds) ids.push_back(b.id);
      bool found = false;
      for (const auto& b : m.beds) found |= b.id == *id;
      if (!found) {
        error(path + "/bed", fmt::format("no bed '{}'{}", *id, didYouMean(*id, ids)));
        return std::nullopt;
      }
      s.kind = SoluteSite::Kind::Bed, s.id = *id, s.compartment = 1;
      if (o.contains("compartment")) {
        auto c = str("compartment");
        if (!c) return std::nullopt;
        const std::vector<std::string> names = {"arterioles", "capillaries", "venules"};
        auto it = std::find(names.begin(), names.end(), *c);
        if (it == names.end()) {
          error(path + "/compartment",
                fmt::format("no bed compartment '{}' (arterioles, capillaries, venules){}", *c, didYouMean(*c, names)));
          return std::nullopt;
        }
        s.compartment = int(it - names.begin());
      }
    } else if (o.contains("chamber")) {
      unknownKeys(o, path, {"chamber"});
      auto id = str("chamber");
      if (!id) return std::nullopt;
      const std::vector<std::string> names = {"ra", "rv", "la", "lv"};
      if (!m.heart || std::find(names.begin(), names.end(), *id) == names.end()) {
        error(path + "/chamber", m.heart
                                     ? fmt::format("no chamber '{}' (ra, rv, la, lv){}", *id, didYouMean(*id, names))
                                     : std::string("the model has no heart"));
        return std::nullopt;
      }
      s.kind = SoluteSite::Kind::Chamber, s.id = *id;
    } else {
      unknownKeys(o, path, {"pulmonary"});
      auto id = str("pulmonary");
      if (!id) return std::nullopt;
      std::vector<std::string> ids;
      if (m.heart)
        for (const auto& c : m.heart->compartments) ids.push_back(c.id);
      if (std::find(ids.begin(), ids.end(), *id) == ids.end()) {
        error(path + "/pulmonary", fmt::format("no pulmonary compartment '{}'{}", *id, didYouMean(*id, ids)));
        return std::nullopt;
      }
      s.kind = SoluteSite::Kind::Pulmonary, s.id = *id;
    }
    return s;
  }

  /// "mg/L" → amount "mg", volume 1e-3 m³; "s" → amount "s", volume 1e-3 (rates in s·L/s).
  bool unit(SoluteSpec& s, const std::string& path) {
    const auto slash = s.unit.find('/');
    if (s.unit.empty()) {
      error(path, "the concentration unit is empty (e.g. \"mg/L\", \"pmol/L\", \"s\" for blood age)");
      return false;
    }
    if (slash == std::string::npos) {
      s.amountUnit = s.unit, s.volumeUnit = 1e-3;
      return true;
    }
    s.amountUnit = s.unit.substr(0, slash);
    const std::string vol = s.unit.substr(slash + 1);
    static const std::vector<std::pair<std::string, double>> vols = {
        {"L", 1e-3}, {"l", 1e-3}, {"dL", 1e-4}, {"dl", 1e-4}, {"mL", 1e-6}, {"ml", 1e-6}, {"m3", 1.0}, {"m^3", 1.0}};
    for (const auto& [name, f] : vols)
      if (vol == name) {
        s.volumeUnit = f;
        return !s.amountUnit.empty() || (error(path, "the unit '" + s.unit + "' names no amount"), false);
      }
    error(path, fmt::format("the concentration unit '{}' has volume '{}': accepted L, dL, mL, m3", s.unit, vol));
    return false;
  }
};

}  // namespace

std::vector<SoluteSpec> readSolutes(const json& j, const Model& m, std::vector<ModelIssue>& issues) {
  Reader r{m, issues};
  std::vector<SoluteSpec> out;
  if (!j.is_array()) {
    r.error("/solutes", "'solutes' must be an array of solutes");
    return out;
  }
  std::set<std::string> ids;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string path = fmt::format("/solutes/{}", i);
    const json& o = j[i];
    if (!o.is_object()) {
      r.error(path, "a solute must be an object with 'id' and 'unit'");
      continue;
    }
    r.unknownKeys(o, path,
                  {"id", "unit", "initial", "diffusivity_m2_s", "volumetric_source", "sources", "clearances", "fixed"});
    SoluteSpec s;
    const std::size_t before = issues.size();
    if (!o.contains("id") || !o["id"].is_string() || o["id"].get<std::string>().empty())
      r.error(path + "/id", "missing or empty 'id' (a string)");
    else if (const auto id = o["id"].get<std::string>(); id.find('/') != std::string::npos || id == ".")
      r.error(path + "/id", fmt::format("'{}': a solute id names its group in results.h5 (solutes/<id>), so it holds "
                                        "no '/' and is not '.'",
                                        id));
    else
      s.id = o["id"].get<std::string>();
    if (!s.id.empty() && !ids.insert(s.id).second) r.error(path + "/id", fmt::format("duplicate solute id '{}'", s.id));
    if (!o.contains("unit") || !o["unit"].is_string())
      r.error(path + "/unit", "missing 'unit' (a string: \"mg/L\", \"pmol/L\", \"s\" …)");
    else {
      s.unit = o["unit"].get<std::string>();
      r.unit(s, path + "/unit");
    }
    const std::string cu = s.unit.empty() ? "concentration" : s.unit;
    const std::string ru = s.unit.find('/') != std::string::npos ? s.amountUnit + "/s" : cu + "·L/s";
    s.initial = r.number(o, "initial", path, false, 0.0, INFINITY, cu.c_str()).value_or(0.0);
    s.diffusivity = r.number(o, "diffusivity_m2_s", path, false, 0.0, 1e-3, "m²/s").value_or(0.0);
    s.volumetricSource =
        r.number(o, "volumetric_source", path, false, 0.0, INFINITY, (cu + "/s").c_str()).value_or(0.0);
    auto list = [&](const char* key, auto&& each) {
      auto it = o.find(key);
      if (it == o.end()) return;
      if (!it->is_array()) {
        r.error(path + "/" + key, fmt::format("'{}' must be an array", key));
        return;
      }
      for (std::size_t k = 0; k < it->size(); ++k) {
        const std::string p = fmt::format("{}/{}/{}", path, key, k);
        const json& e = (*it)[k];
        if (!e.is_object()) {
          r.error(p, "must be an object with a 'site'");
          continue;
        }
        if (!e.contains("site")) {
          r.error(p + "/site", "missing 'site'");
          continue;
        }
        auto st = r.site(e["site"], p + "/site");
        if (st) each(e, p, *st);
      }
    };
    list("sources", [&](const json& e, const std::string& p, const SoluteSite& st) {
      r.unknownKeys(e, p, {"site", "rate", "start_s", "duration_s", "rate_table"});
      SoluteSpec::Source src;
      src.site = st;
      if (e.contains("rate_table")) {
        for (const char* k : {"rate", "start_s", "duration_s"})
          if (e.contains(k))
            r.error(fmt::format("{}/{}", p, k),
                    fmt::format("a source gives either 'rate' (with 'start_s', 'duration_s') or 'rate_table', "
                                "not both ('{}' and 'rate_table')",
                                k));
        if (r.rateTable(e["rate_table"], p + "/rate_table", ru, src)) s.sources.push_back(src);
        return;
      }
      auto rate = r.number(e, "rate", p, true, 0.0, INFINITY, ru.c_str());
      src.start = r.number(e, "start_s", p, false, 0.0, INFINITY, "s").value_or(0.0);
      if (e.contains("duration_s")) {
        auto d = r.number(e, "duration_s", p, true, 0.0, INFINITY, "s", true);
        if (d) src.duration = *d;
      }
      if (rate) src.rate = *rate, s.sources.push_back(src);
    });
    list("clearances", [&](const json& e, const std::string& p, const SoluteSite& st) {
      r.unknownKeys(e, p, {"site", "k_per_s", "extraction_fraction"});
      const bool hasK = e.contains("k_per_s"), hasE = e.contains("extraction_fraction");
      if (hasK == hasE) {
        r.error(p,
                "a clearance gives exactly one of 'k_per_s' (a first-order rate, 1/s) and 'extraction_fraction' "
                "(E in [0, 1) of the site's through-flow)");
        return;
      }
      if (hasK) {
        if (auto k = r.number(e, "k_per_s", p, true, 0.0, INFINITY, "1/s")) s.clearances.push_back({st, *k, {}});
        return;
      }
      auto E = r.number(e, "extraction_fraction", p, true, 0.0, 1.0, "fraction of the through-flow");
      if (E && *E >= 1.0) {
        r.error(p + "/extraction_fraction",
                fmt::format("'extraction_fraction' = {:g} is outside the accepted range [0, 1): E = 1 would be an "
                            "infinite clearance Q E / (1 - E)",
                            *E));
        return;
      }
      if (E) s.clearances.push_back({st, 0.0, *E});
    });
    list("fixed", [&](const json& e, const std::string& p, const SoluteSite& st) {
      r.unknownKeys(e, p, {"site", "c"});
      if (auto c = r.number(e, "c", p, true, 0.0, INFINITY, cu.c_str())) s.fixed.push_back({st, *c});
    });
    if (issues.size() == before) out.push_back(std::move(s));
  }
  return out;
}

}  // namespace hemoloop::model
