#include "io/ReportData.hpp"

#include "io/CsvTable.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <hdf5.h>
#include <array>
#include <map>
#include <set>
#include <sstream>

#include "io/Hdf5Handle.hpp"
#include "io/ProbeCsvWriter.hpp"  // OutputError
#include "physics/Units.hpp"

namespace hemoloop::io {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kMmHg = physics::kPaPerMmHg, kMl = physics::kM3PerMl;

// The vessels of the paper's figures, as numbered in the whole-body model (Liu & Suito).
const std::vector<std::string> kAortaVessels = {"1", "2", "4", "8", "35", "37", "101", "103", "38", "39"};  // Fig. 7
const std::vector<std::string> kPortalVessels = {"59", "60", "61", "62", "63", "64", "65"};                 // Fig. 8
const std::vector<std::string> kFig9Vessels = {"1", "4", "8", "103", "100", "102", "63", "64", "70", "86", "107"};

// ---------------------------------------------------------------- HDF5 reading

using H5 = Hdf5Handle;

class H5Reader {
 public:
  explicit H5Reader(const std::string& path)
      : path_(path), file_(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose) {
    if (!file_.ok()) throw OutputError("report: cannot open " + path + " (not an HDF5 file?)");
  }

  /// Whether every component of "a/b/c" exists.
  bool has(const std::string& name) const {
    std::string prefix;
    std::istringstream ss(name);
    for (std::string part; std::getline(ss, part, '/');) {
      prefix += (prefix.empty() ? "" : "/") + part;
      if (H5Lexists(file_, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    return true;
  }

  /// A float dataset, flattened, and its dimensions.
  std::vector<double> numbers(const std::string& name, std::vector<hsize_t>* dims = nullptr) const {
    H5 d(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d.ok()) throw OutputError(fmt::format("report: {} has no dataset {}", path_, name));
    H5 space(H5Dget_space(d), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space);
    std::vector<hsize_t> dd(static_cast<std::size_t>(std::max(rank, 0)));
    if (rank > 0) H5Sget_simple_extent_dims(space, dd.data(), nullptr);
    hsize_t total = 1;
    for (auto x : dd) total *= x;
    std::vector<double> v(total);
    if (total > 0 && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      throw OutputError(fmt::format("report: cannot read {} from {}", name, path_));
    if (dims) *dims = dd;
    return v;
  }

  /// A 1-D dataset of fixed-length strings.
  std::vector<std::string> strings(const std::string& name) const {
    H5 d(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d.ok()) throw OutputError(fmt::format("report: {} has no dataset {}", path_, name));
    H5 ftype(H5Dget_type(d), H5Tclose);
    if (H5Tget_class(ftype) != H5T_STRING || H5Tis_variable_str(ftype) > 0)
      throw OutputError(fmt::format("report: {} in {} is not a fixed-length string dataset", name, path_));
    const std::size_t w = H5Tget_size(ftype);
    H5 space(H5Dget_space(d), H5Sclose);
    hsize_t n = 0;
    if (H5Sget_simple_extent_ndims(space) == 1) H5Sget_simple_extent_dims(space, &n, nullptr);
    std::vector<char> buf(w * n + 1, '\0');
    H5 mtype(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mtype, w);
    if (n > 0 && H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
      throw OutputError(fmt::format("report: cannot read {} from {}", name, path_));
    std::vector<std::string> out;
    for (hsize_t i = 0; i < n; ++i) {
      const char* s = buf.data() + i * w;
      out.emplace_back(s, strnlen(s, w));
    }
    return out;
  }

  hid_t file() const { return file_; }

 private:
  std::string path_;
  H5 file_;
};

/// Row r of a [rows][n] block starting at `offset` in flat data.
std::vector<double> row(const std::vector<double>& flat, std::size_t offset, std::size_t n) {
  return {flat.begin() + static_cast<long>(offset), flat.begin() + static_cast<long>(offset + n)};
}

// ---------------------------------------------------------------- helpers

std::string idString(const json& j) {
  if (j.is_string()) return j.get<std::string>();
  if (j.is_number_integer()) return std::to_string(j.get<long long>());
  if (j.is_number()) return fmt::format("{}", j.get<double>());
  return "";
}

double round1(double v, double step) { return std::round(v / step) * step; }

json readJsonFile(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw OutputError(fmt::format("report: cannot read {} ({})", path, what));
  try {
    return json::parse(in, nullptr, true, true);
  } catch (const json::exception& e) {
    throw OutputError(fmt::format("report: {} is not valid JSON: {}", path, e.what()));
  }
}

std::string trim(std::string s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

/// A number from text such as "38.3", "~9.2", "83-93" (then the midpoint, with low/high).
struct Parsed {
  bool has = false, approx = false, range = false;
  double value = NAN, low = NAN, high = NAN;
};
Parsed parseValue(std::string s) {
  Parsed p;
  s = trim(s);
  if (s.empty()) return p;
  if (s[0] == '~') p.approx = true, s = trim(s.substr(1));
  char* end = nullptr;
  const double a = std::strtod(s.c_str(), &end);
  if (end == s.c_str()) return p;
  std::string rest = trim(end);
  if (!rest.empty() && rest[0] == '-') {
    rest = trim(rest.substr(1));
    char* e2 = nullptr;
    const double b = std::strtod(rest.c_str(), &e2);
    if (e2 != rest.c_str()) {
      p.range = true, p.low = std::min(a, b), p.high = std::max(a, b), p.value = 0.5 * (a + b), p.has = true;
      return p;
    }
  }
  p.has = true, p.value = a;
  return p;
}

/// The model file: vessel laws and names, and the layout block (if any).
struct ModelInfo {
  bool read = false;
  std::string note;
  std::map<std::string, std::string> law, name;
  json layout;  // null when absent
  std::string aorta;
  bool heart = false;
  std::vector<std::string> ids;  ///< the vessels, in file order
};

ModelInfo readModel(const std::string& path) {
  ModelInfo mi;
  if (path.empty()) {
    mi.note = "summary.json names no model file";
    return mi;
  }
  if (!fs::exists(path)) {
    mi.note = "the model file " + path + " is no longer there";
    return mi;
  }
  const auto ext = fs::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") {
    mi.note = "an openBF model (" + path + "): every vessel is an artery; it has no layout";
    return mi;
  }
  json m;
  try {
    std::ifstream in(path);
    m = json::parse(in, nullptr, true, true);
  } catch (const json::exception& e) {
    mi.note = "the model file " + path + " could not be read: " + e.what();
    return mi;
  }
  mi.read = true;
  if (m.contains("vessels") && m["vessels"].is_array())
    for (const auto& v : m["vessels"]) {
      if (!v.is_object() || !v.contains("id")) continue;
      const std::string id = idString(v["id"]);
      mi.ids.push_back(id);
      mi.law[id] = v.value("law", std::string("artery"));
      mi.name[id] = v.value("name", id);
    }
  mi.heart = m.contains("heart") && m["heart"].is_object();
  if (mi.heart && m["heart"].contains("aorta")) mi.aorta = idString(m["heart"]["aorta"]);
  if (m.contains("layout") && m["layout"].is_object()) {
    const auto& L = m["layout"];
    json layout = {{"vessels", json::object()}, {"beds", json::object()}, {"heart", nullptr}, {"canvas", nullptr}};
    auto point = [](const json& p) -> json {
      if (p.is_array() && p.size() == 2 && p[0].is_number() && p[1].is_number())
        return json::array({p[0].get<double>(), p[1].get<double>()});
      return nullptr;
    };
    if (L.contains("vessels") && L["vessels"].is_object())
      for (const auto& [id, line] : L["vessels"].items()) {
        if (!id.empty() && id[0] == '_') continue;
        json pts = json::array();
        if (line.is_array())
          for (const auto& p : line)
            if (auto q = point(p); !q.is_null()) pts.push_back(q);
        if (pts.size() >= 2) layout["vessels"][id] = pts;
      }
    if (L.contains("beds") && L["beds"].is_object())
      for (const auto& [id, p] : L["beds"].items())
        if (auto q = point(p); !q.is_null() && id[0] != '_') layout["beds"][id] = q;
    if (L.contains("heart")) layout["heart"] = point(L["heart"]);
    if (L.contains("_canvas")) layout["canvas"] = point(L["_canvas"]);
    if (L.contains("canvas")) layout["canvas"] = point(L["canvas"]);
    if (!layout["vessels"].empty()) mi.layout = layout;
  }
  return mi;
}

/// probes.csv (probe,t_s,P_Pa,Q_m3_s,A_m2, one row per probe per output time) as decimated
/// series per probe, for a run without results.h5 (a fixed-length run).
json readProbes(const std::string& path, const json& probeInfo, std::size_t maxSamples) {
  CsvTable table;
  try {
    table = CsvTable::read(path);
  } catch (const std::runtime_error&) {  // missing or malformed: the report goes without probes
    return nullptr;
  }
  const auto& h = table.header();
  if (h.size() < 4 || h[0] != "probe" || h[1] != "t_s" || h[2] != "P_Pa" || h[3] != "Q_m3_s") return nullptr;
  std::vector<std::string> order;
  std::map<std::string, std::array<std::vector<double>, 3>> series;  // t, P, Q
  std::vector<std::vector<double>> columns;
  try {
    for (const char* c : {"t_s", "P_Pa", "Q_m3_s"}) columns.push_back(table.numbers(c));
  } catch (const std::runtime_error&) {
    return nullptr;
  }
  const auto& names = table.text("probe");
  for (std::size_t i = 0; i < table.rows(); ++i) {
    auto it = series.find(names[i]);
    if (it == series.end())
      it = series.emplace(names[i], std::array<std::vector<double>, 3>{}).first, order.push_back(names[i]);
    for (int k = 0; k < 3; ++k) it->second[k].push_back(columns[k][i]);
  }
  if (order.empty()) return nullptr;
  const auto& t0 = series[order[0]][0];
  const std::size_t stride = decimationStride(t0.size(), maxSamples);
  json out = {{"t", compactSeries(decimate(t0, stride), 1.0, 6)},
              {"samples_full", t0.size()},
              {"stride", stride},
              {"series", json::array()}};
  for (const auto& name : order) {
    const auto& s = series[name];
    if (s[0].size() != t0.size()) continue;  // not on the common time grid
    json p = {{"name", name},
              {"P", compactSeries(decimate(s[1], stride), 1 / kMmHg, 4)},
              {"Q", compactSeries(decimate(s[2], stride), 1 / kMl, 4)}};
    if (probeInfo.is_object() && probeInfo.contains(name) && probeInfo[name].is_object()) {
      p["vessel"] = probeInfo[name].value("vessel", std::string());
      if (probeInfo[name].contains("x_m")) p["x_cm"] = probeInfo[name]["x_m"].get<double>() * 100;
    }
    out["series"].push_back(p);
  }
  return out;
}

/// results.h5's /solutes for the page: per solute the midpoint of every vessel, the capillaries
/// of every bed, the chambers and the pulmonary compartments (the body map's colours), and the
/// curves at the chosen sites, on one decimated time axis of the whole run. Null without /solutes.
json readSoluteData(const H5Reader& r, const std::string& h5, const json& summary, const ModelInfo& mi,
                    std::size_t maxSamples) {
  if (!r.has("solutes/id") || !r.has("solutes/time_s")) return nullptr;
  const auto ids = r.strings("solutes/id");
  const auto units = r.has("solutes/unit") ? r.strings("solutes/unit") : std::vector<std::string>(ids.size());
  const auto t = r.numbers("solutes/time_s");
  const std::size_t n = t.size();
  const std::size_t stride = decimationStride(n, maxSamples);
  long long coupled = static_cast<long long>(n);
  {
    H5 d(H5Dopen2(r.file(), "solutes/time_s", H5P_DEFAULT), H5Dclose);
    if (H5Aexists(d, "coupled_samples") > 0) {
      H5 a(H5Aopen(d, "coupled_samples", H5P_DEFAULT), H5Aclose);
      if (!a.ok() || H5Aread(a, H5T_NATIVE_LLONG, &coupled) < 0)
        throw OutputError("report: cannot read solutes/time_s's coupled_samples from " + h5);
    }
  }
  const auto vesselIds = r.has("vessels/id") ? r.strings("vessels/id") : std::vector<std::string>();
  const auto bedIds = r.has("beds/id") ? r.strings("beds/id") : std::vector<std::string>();
  const auto pulmonaryIds =
      r.has("heart/pulmonary_compartment") ? r.strings("heart/pulmonary_compartment") : std::vector<std::string>();
  const std::vector<std::string> chambers = {"ra", "rv", "la", "lv"};
  json out = {{"t", compactSeries(decimate(t, stride), 1.0, 6)},
              {"samples_full", n},
              {"stride", stride},
              {"coupled_samples", coupled},
              {"replay_start_s", coupled < static_cast<long long>(n) ? json(t[std::size_t(coupled)]) : json(nullptr)},
              {"vessels", vesselIds},
              {"beds", bedIds},
              {"chambers", chambers},
              {"pulmonary", pulmonaryIds},
              {"list", json::array()}};
  auto vesselIndex = [&](const std::string& id) {
    const auto it = std::find(vesselIds.begin(), vesselIds.end(), id);
    return it == vesselIds.end() ? -1 : static_cast<int>(it - vesselIds.begin());
  };
  for (std::size_t s = 0; s < ids.size(); ++s) {
    const std::string g = "solutes/" + ids[s] + "/";
    auto block = [&](const char* name, std::size_t rows, std::size_t cols) {  // [rows][cols][n] or empty
      std::vector<hsize_t> dims;
      if (!r.has(g + name)) return std::vector<double>();
      auto v = r.numbers(g + name, &dims);
      const bool ok = cols == 0 ? dims.size() == 2 && dims[0] == rows && dims[1] == n
                                : dims.size() == 3 && dims[0] == rows && dims[1] == cols && dims[2] == n;
      if (!ok)
        throw OutputError(fmt::format("report: {}: {}{} does not have the shape [{}]{}[{}]", h5, g, name, rows,
                                      cols ? fmt::format("[{}]", cols) : std::string(), n));
      return v;
    };
    const auto Vc = block("vessels", vesselIds.size(), 3), Bc = block("beds", bedIds.size(), 3);
    const auto Cc = block("chambers", 4, 0), Pc = block("pulmonary", pulmonaryIds.size(), 0);
    auto series = [&](const std::vector<double>& flat, std::size_t offset) {
      return compactSeries(decimate(row(flat, offset, n), stride), 1.0, 4);
    };
    json sol = {{"id", ids[s]},           {"unit", units[s]},          {"vessels", json::array()},
                {"beds", json::array()},  {"chambers", json::array()}, {"pulmonary", json::array()},
                {"curves", json::array()}};
    if (!Vc.empty())
      for (std::size_t v = 0; v < vesselIds.size(); ++v) sol["vessels"].push_back(series(Vc, (v * 3 + 1) * n));
    if (!Bc.empty())
      for (std::size_t b = 0; b < bedIds.size(); ++b) sol["beds"].push_back(series(Bc, (b * 3 + 1) * n));
    if (!Cc.empty())
      for (std::size_t c = 0; c < 4; ++c) sol["chambers"].push_back(series(Cc, c * n));
    if (!Pc.empty())
      for (std::size_t k = 0; k < pulmonaryIds.size(); ++k) sol["pulmonary"].push_back(series(Pc, k * n));
    // The chosen sites: the aortic root, the pulmonary artery, the whole-body model's right
    // radial (40, "R. radius") and femoral (49) arteries and internal jugular vein (90), and every
    // source.
    json& curves = sol["curves"];
    std::set<std::string> seen;
    auto vesselCurve = [&](const std::string& label, const std::string& id, int site) {
      const int v = vesselIndex(id);
      if (v < 0 || Vc.empty() || !seen.insert(fmt::format("v{}/{}", v, site)).second) return;
      static const char* sites[3] = {"inlet", "midpoint", "outlet"};
      curves.push_back(
          {{"label", label},
           {"where", fmt::format("vessel {} {}, {}", id, mi.name.count(id) ? mi.name.at(id) : id, sites[site])},
           {"c", series(Vc, (std::size_t(v) * 3 + std::size_t(site)) * n)}});
    };
    auto listCurve = [&](const std::string& label, const std::string& where, const std::vector<double>& flat,
                         const std::vector<std::string>& names, const std::string& id, const char* key) {
      const auto it = std::find(names.begin(), names.end(), id);
      if (it == names.end() || flat.empty() || !seen.insert(std::string(key) + id).second) return;
      curves.push_back({{"label", label}, {"where", where}, {"c", series(flat, std::size_t(it - names.begin()) * n)}});
    };
    if (!mi.aorta.empty()) vesselCurve("aortic root", mi.aorta, 0);
    if (!pulmonaryIds.empty()) {
      const std::string pa = std::find(pulmonaryIds.begin(), pulmonaryIds.end(), "pas") != pulmonaryIds.end()
                                 ? "pas"
                                 : pulmonaryIds.front();
      listCurve("pulmonary artery", "pulmonary compartment " + pa, Pc, pulmonaryIds, pa, "p");
    }
    // Only where the model file's name says it is that vessel (another model numbers its own).
    auto named = [&](const std::string& id, const char* word) {
      std::string nm = mi.name.count(id) ? mi.name.at(id) : std::string();
      std::transform(nm.begin(), nm.end(), nm.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
      return nm.find(word) != std::string::npos;
    };
    if (named("40", "radi")) vesselCurve("radial artery", "40", 1);
    if (named("49", "femoral")) vesselCurve("femoral artery", "49", 1);
    if (named("90", "jugular")) vesselCurve("internal jugular vein", "90", 1);
    const json src = summary.contains("transport") && summary["transport"].contains("solutes") &&
                             summary["transport"]["solutes"].contains(ids[s])
                         ? summary["transport"]["solutes"][ids[s]].value("sources", json::array())
                         : json::array();
    for (const auto& so : src) {
      if (!so.contains("site") || !so["site"].is_object()) continue;
      const json& site = so["site"];
      if (site.contains("vessel")) {
        const double x = site.value("position", 0.5);
        vesselCurve("source", idString(site["vessel"]), x < 0.25 ? 0 : x > 0.75 ? 2 : 1);
      } else if (site.contains("chamber")) {
        listCurve("source", "heart chamber " + idString(site["chamber"]), Cc, chambers, idString(site["chamber"]), "c");
      } else if (site.contains("pulmonary")) {
        listCurve("source", "pulmonary compartment " + idString(site["pulmonary"]), Pc, pulmonaryIds,
                  idString(site["pulmonary"]), "p");
      } else if (site.contains("bed") && !Bc.empty()) {
        const auto it = std::find(bedIds.begin(), bedIds.end(), idString(site["bed"]));
        const std::string comp = site.value("compartment", std::string("capillaries"));
        const int k = comp == "arterioles" ? 0 : comp == "venules" ? 2 : 1;
        if (it != bedIds.end() && seen.insert("b" + *it + comp).second)
          curves.push_back({{"label", "source"},
                            {"where", "bed " + *it + " " + comp},
                            {"c", series(Bc, (std::size_t(it - bedIds.begin()) * 3 + std::size_t(k)) * n)}});
      }
    }
    out["list"].push_back(sol);
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------- building blocks

std::string defaultReferenceCsvPath() {
  return (fs::path(HEMOLOOP_SOURCE_DIR) / "data" / "physiology" / "mean_flows_reference.csv")
      .lexically_normal()
      .string();
}

std::size_t decimationStride(std::size_t n, std::size_t maxSamples) {
  if (maxSamples < 2 || n <= maxSamples) return 1;
  return (n - 2) / (maxSamples - 1) + 1;  // ceil((n - 1) / (maxSamples - 1))
}

std::vector<double> decimate(const std::vector<double>& y, std::size_t stride) {
  std::vector<double> out;
  if (y.empty()) return out;
  stride = std::max<std::size_t>(stride, 1);
  for (std::size_t k = 0; k < y.size(); k += stride) out.push_back(y[k]);
  if ((y.size() - 1) % stride != 0) out.push_back(y.back());
  return out;
}

json compactSeries(const std::vector<double>& y, double scale, int digits) {
  double big = 0;
  for (double v : y)
    if (std::isfinite(v)) big = std::max(big, std::abs(v * scale));
  // The rounding step: `digits` significant digits of the largest value.
  const double step = big > 0 ? std::pow(10.0, std::floor(std::log10(big)) - (digits - 1)) : 1.0;
  json out = json::array();
  for (double v : y) {
    if (!std::isfinite(v)) {
      out.push_back(nullptr);
      continue;
    }
    double r = round1(v * scale, step);
    if (step >= 1) r = std::round(r);  // keeps integers integral in the dump
    if (r == 0) r = 0;                 // no "-0.0"
    // Printing through a short decimal string gives the JSON dump its shortest form.
    const int decimals = step >= 1 ? 0 : static_cast<int>(std::lround(-std::log10(step)));
    out.push_back(std::strtod(fmt::format("{:.{}f}", r, decimals).c_str(), nullptr));
  }
  return out;
}

std::vector<std::string> splitCsvLine(const std::string& line) { return CsvTable::splitLine(line); }

json readReferenceFlows(const std::string& path) {
  json ref = {{"path", path}, {"available", false}, {"rows", json::array()}, {"comments", json::array()}};
  if (!std::ifstream(path)) {
    ref["note"] = "the literature values (" + path + ") are not on this machine";
    return ref;
  }
  CsvTable table;
  try {
    table = CsvTable::read(path, {.ragged = true});
  } catch (const std::runtime_error&) {  // no header: no rows
    ref["note"] = "the literature file (" + path + ") holds no rows";
    return ref;
  }
  for (const auto& c : table.comments()) ref["comments"].push_back(trim(c));
  for (std::size_t i = 0; i < table.rows(); ++i) {
    std::map<std::string, std::string> r;
    for (const auto& h : table.header()) r[trim(h)] = trim(table.text(h)[i]);
    json row;
    json ids = json::array();
    std::istringstream ss(r["liu_vessel_no"]);
    for (std::string id; std::getline(ss, id, '/');)
      if (!trim(id).empty()) ids.push_back(trim(id));
    row["ids"] = ids;
    for (const char* k : {"vessel", "quantity", "population", "source", "status", "notes"}) row[k] = r[k];
    const Parsed v = parseValue(r["value_ml_per_s"]);
    const Parsed vl = parseValue(r["value_L_per_min"]);
    const Parsed sd = parseValue(r["sd_L_per_min"]);
    const double perLmin = 1000.0 / 60.0;
    row["value_ml_s"] = v.has ? json(v.value) : vl.has ? json(vl.value * perLmin) : json(nullptr);
    row["approximate"] = v.approx || vl.approx;
    if (v.range)
      row["low_ml_s"] = v.low, row["high_ml_s"] = v.high;
    else if (vl.range)
      row["low_ml_s"] = vl.low * perLmin, row["high_ml_s"] = vl.high * perLmin;
    row["sd_ml_s"] = sd.has ? json(sd.value * perLmin) : json(nullptr);
    row["value_text"] = r["value_ml_per_s"];
    ref["rows"].push_back(row);
  }
  ref["available"] = !ref["rows"].empty();
  if (!ref["available"].get<bool>()) ref["note"] = "the literature file (" + path + ") holds no rows";
  return ref;
}

json normalizeScaling(const json& raw) {
  // Accepted shapes:
  //   {"schedulers": {"sjf": {"p": [...], "S": [...], ...}, ...}, ...}
  //   {"schedulers": [{"name"|"scheduler": "sjf", "p": [...], ...}, ...], ...}
  //   {"sjf": {"p": [...], ...}, ...}
  //   [{"scheduler": "sjf", "p": 2, "S": 1.9, ...}, ...]  (one record per point)
  // Metric keys are matched without regard to case, '_' and '-': p (or cores, threads), S
  // (speedup), E (efficiency), C_Loss, C_Var.
  auto canon = [](std::string k) {
    std::string c;
    for (char ch : k)
      if (ch != '_' && ch != '-' && ch != ' ') c += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (c == "cores" || c == "threads" || c == "workers" || c == "ncores") return std::string("p");
    if (c == "speedup") return std::string("s");
    if (c == "efficiency") return std::string("e");
    return c;
  };
  const std::map<std::string, std::string> metric = {
      {"p", "p"}, {"s", "S"}, {"e", "E"}, {"closs", "C_Loss"}, {"cvar", "C_Var"}};
  auto flags = [](const json& v) {  // "measured": [true, false, ...] (else predicted, e.g. by the schedule simulator)
    json a = json::array();
    for (const auto& x : v) a.push_back(x.is_boolean() ? x.get<bool>() : x.is_number() ? x.get<double>() != 0 : true);
    return a;
  };
  json out = {{"schedulers", json::array()}, {"meta", json::object()}};
  auto fromObject = [&](const std::string& name, const json& o) {
    json s = {{"name", name}};
    for (const auto& [k, v] : o.items()) {
      if (canon(k) == "measured" && v.is_array()) s["measured"] = flags(v);
      const auto it = metric.find(canon(k));
      if (it == metric.end() || !v.is_array()) continue;
      json arr = json::array();
      for (const auto& x : v) arr.push_back(x.is_number() ? json(x.get<double>()) : json(nullptr));
      s[it->second] = arr;
    }
    if (!s.contains("p")) return;
    if (!s.contains("E") && s.contains("S") && s["S"].size() == s["p"].size()) {
      json e = json::array();
      for (std::size_t i = 0; i < s["p"].size(); ++i)
        e.push_back(s["S"][i].is_number() && s["p"][i].is_number() && s["p"][i].get<double>() > 0
                        ? json(s["S"][i].get<double>() / s["p"][i].get<double>())
                        : json(nullptr));
      s["E"] = e, s["E_derived"] = true;
    }
    out["schedulers"].push_back(s);
  };
  auto looksLikeSeries = [&](const json& o) {
    if (!o.is_object()) return false;
    for (const auto& [k, v] : o.items())
      if (canon(k) == "p" && v.is_array()) return true;
    return false;
  };
  auto fromRecords = [&](const json& arr) {
    std::map<std::string, json> by;
    std::vector<std::string> order;
    for (const auto& r : arr) {
      if (!r.is_object()) continue;
      std::string name = r.contains("scheduler") ? idString(r["scheduler"])
                         : r.contains("name")    ? idString(r["name"])
                                                 : "run";
      if (!by.count(name)) order.push_back(name), by[name] = json::object();
      for (const auto& [k, v] : r.items()) {
        const auto it = metric.find(canon(k));
        if (it != metric.end()) by[name][it->second].push_back(v.is_number() ? json(v.get<double>()) : json(nullptr));
      }
    }
    for (const auto& n : order) fromObject(n, by[n]);
  };
  const json* body = &raw;
  if (raw.is_object() && raw.contains("schedulers")) body = &raw["schedulers"];
  if (body->is_object()) {
    for (const auto& [k, v] : body->items())
      if (looksLikeSeries(v)) fromObject(k, v);
  } else if (body->is_array()) {
    bool records = false;
    for (const auto& r : *body)
      if (r.is_object())
        for (const auto& [k, v] : r.items())
          if (canon(k) == "p" && v.is_number()) records = true;
    if (records)
      fromRecords(*body);
    else
      for (const auto& r : *body)
        if (looksLikeSeries(r))
          fromObject(r.contains("name")        ? idString(r["name"])
                     : r.contains("scheduler") ? idString(r["scheduler"])
                                               : "run",
                     r);
  }
  // "order": [names] (a replay writes one) puts those schedulers first, in that order.
  if (raw.is_object() && raw.contains("order") && raw["order"].is_array()) {
    json sorted = json::array(), rest = out["schedulers"];
    for (const auto& n : raw["order"])
      for (auto it = rest.begin(); it != rest.end(); ++it)
        if ((*it)["name"] == n) {
          sorted.push_back(*it);
          rest.erase(it);
          break;
        }
    for (const auto& s : rest) sorted.push_back(s);
    out["schedulers"] = sorted;
  }
  if (raw.is_object())
    for (const auto& [k, v] : raw.items()) {
      if (k != "schedulers" && v.is_primitive() && !looksLikeSeries(v)) out["meta"][k] = v;
      // The schedule simulator's check at p = 2: {"sjf": {"ratio": predicted / measured, ...}}.
      if (k == "p2_check" && v.is_object()) out["p2_check"] = v;
      // A replay of a cost profile (`hemoloop scaling --costs`): what was replayed.
      if (k == "replay" && v.is_object()) out["replay"] = v;
      // `hemoloop scaling --time-to-periodic`: the iteration against the monolithic marcher.
      if (k == "time_to_periodic" && v.is_object()) out["time_to_periodic"] = v;
    }
  return out;
}

// ---------------------------------------------------------------- the whole report's data

json collectReportData(const std::string& dirIn, const ReportDataOptions& opt) {
  const fs::path dir(dirIn);
  json summary;
  bool scalingOnly = false;
  if (!fs::exists(dir / "summary.json") && fs::exists(dir / "scaling.json")) {
    // The output of a scaling run alone: what it ran comes from scaling.json.
    const json sc = readJsonFile((dir / "scaling.json").string(), "a scaling run's results");
    summary = {{"model", sc.value("model", std::string("model"))},
               {"model_file", sc.value("model_file", std::string())},
               {"status", "scaling run"}};
    scalingOnly = true;
  } else {
    summary =
        readJsonFile((dir / "summary.json").string(), "a run's summary; is " + dirIn + " a run's output directory?");
  }
  if (!summary.is_object()) throw OutputError("report: " + (dir / "summary.json").string() + " is not a JSON object");

  json d;
  d["dir"] = fs::absolute(dir).lexically_normal().string();
  json s = summary;
  s.erase("probes");  // per-probe statistics: probes.csv's business, large for the whole body
  d["summary"] = s;
  d["notes"] = json::array();
  d["figures"] = {{"aorta", kAortaVessels}, {"portal", kPortalVessels}, {"fig9", kFig9Vessels}};

  const std::string modelFile = summary.value("model_file", std::string());
  const ModelInfo mi = readModel(modelFile);
  if (!mi.note.empty()) d["notes"].push_back(mi.note);
  d["layout"] = mi.layout;
  if (mi.read && mi.layout.is_null()) d["notes"].push_back("the model file has no layout block: no body map");
  d["aorta"] = mi.aorta;
  // What the model has, for the figures a run without results.h5 cannot draw: "not in this
  // model" or "not in this run". Null when the model file could not be read.
  d["model"] = mi.read ? json{{"vessels", mi.ids}, {"heart", mi.heart}} : json(nullptr);

  // The cycle from results.h5.
  const fs::path h5 = dir / "results.h5";
  d["cycle"] = nullptr;
  d["solutes"] = nullptr;
  d["heart"] = nullptr;
  d["J"] = summary.value("J", json::array());
  // results.h5 belongs to this run if its summary says it wrote one (a periodic run with a
  // complete cycle, even one that then failed); before summaries said so, only completed
  // periodic runs wrote one. Any other results.h5 in DIR is not this run's.
  const bool periodicDone =
      summary.contains("cycles") &&
      summary.value("results_h5", summary.value("status", std::string("completed")) == "completed");
  if (fs::exists(h5) && !periodicDone)
    d["notes"].push_back("results.h5 in this directory is from an earlier run (this run wrote none): not shown");
  if (fs::exists(h5) && periodicDone) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    H5Reader r(h5.string());
    std::vector<hsize_t> dims;
    const auto t = r.numbers("time_s");
    const std::size_t n = t.size();
    const std::size_t stride = decimationStride(n, opt.maxSamples);
    json cyc;
    cyc["samples_full"] = n;
    cyc["stride"] = stride;
    cyc["t"] = compactSeries(decimate(t, stride), 1.0, 6);
    json vessels = json::array();
    if (r.has("vessels/id") && r.has("vessels/P") && r.has("vessels/Q")) {
      const auto ids = r.strings("vessels/id");
      const auto names = r.has("vessels/name") ? r.strings("vessels/name") : ids;
      const auto P = r.numbers("vessels/P", &dims);
      const auto Q = r.numbers("vessels/Q");
      const std::size_t V = ids.size();
      if (dims.size() != 3 || dims[0] != V || dims[1] != 3 || dims[2] != n || Q.size() != P.size())
        throw OutputError("report: " + h5.string() +
                          ": vessels/P and vessels/Q do not have the shape [vessels][3][time]");
      for (std::size_t v = 0; v < V; ++v) {
        json ves = {{"id", ids[v]}, {"name", v < names.size() ? names[v] : ids[v]}};
        ves["law"] = mi.law.count(ids[v]) ? mi.law.at(ids[v]) : std::string(mi.read ? "unknown" : "artery");
        json Ps = json::array(), Qs = json::array();
        for (std::size_t site = 0; site < 3; ++site) {
          const std::size_t off = (v * 3 + site) * n;
          Ps.push_back(compactSeries(decimate(row(P, off, n), stride), 1 / kMmHg, 4));
          Qs.push_back(compactSeries(decimate(row(Q, off, n), stride), 1 / kMl, 4));
        }
        ves["P"] = Ps, ves["Q"] = Qs;
        vessels.push_back(ves);
      }
    }
    cyc["vessels"] = vessels;
    if (r.has("beds/id") && r.has("beds/Q")) {
      const auto ids = r.strings("beds/id");
      const auto Q = r.numbers("beds/Q", &dims);
      json beds = json::array();
      if (dims.size() == 3 && dims[0] == ids.size() && dims[2] == n)
        for (std::size_t b = 0; b < ids.size(); ++b)  // capillary flow, for the body map
          beds.push_back(
              {{"id", ids[b]}, {"Q", compactSeries(decimate(row(Q, (b * 3 + 1) * n, n), stride), 1 / kMl, 3)}});
      cyc["beds"] = beds;
    }
    if (r.has("heart/P") && r.has("heart/V")) {
      const auto P = r.numbers("heart/P", &dims);
      const auto Vv = r.numbers("heart/V");
      if (dims.size() == 2 && dims[0] == 4 && dims[1] == n) {
        json heart = {{"chambers", {"ra", "rv", "la", "lv"}}, {"P", json::array()}, {"V", json::array()}};
        for (std::size_t c = 0; c < 4; ++c) {
          heart["P"].push_back(compactSeries(decimate(row(P, c * n, n), stride), 1 / kMmHg, 4));
          heart["V"].push_back(compactSeries(decimate(row(Vv, c * n, n), stride), 1 / kMl, 4));
        }
        if (r.has("heart/valve_Q")) {
          const auto VQ = r.numbers("heart/valve_Q");
          heart["valves"] = {"tricuspid", "pulmonary", "mitral", "aortic"};
          heart["valve_Q"] = json::array();
          for (std::size_t c = 0; c < 4 && VQ.size() >= 4 * n; ++c)
            heart["valve_Q"].push_back(compactSeries(decimate(row(VQ, c * n, n), stride), 1 / kMl, 4));
        }
        d["heart"] = heart;
      }
    }
    if (r.has("convergence/J")) d["J"] = r.numbers("convergence/J");
    d["solutes"] = readSoluteData(r, h5.string(), summary, mi, opt.maxSoluteSamples);
    d["cycle"] = cyc;
  } else if (scalingOnly) {
    d["notes"].push_back(
        "the output of a scaling run (no summary.json): only the scaling figure and the body map apply");
    d["scaling_only"] = true;
  } else {
    // A fixed-length run: its probes over the whole run, from probes.csv.
    d["probes"] = readProbes((dir / "probes.csv").string(), summary.value("probes", json::object()), 1001);
    const bool periodic = summary.contains("cycles");
    d["notes"].push_back(periodic
                             ? "no results.h5 (the run did not finish its cycles): no waveforms of the last cycle"
                             : "a fixed-length run (no results.h5): the cycle figures need a periodic run; the probes "
                               "of probes.csv are shown instead");
  }

  // The glucose–insulin model's series (metabolism.csv), decimated for the page.
  d["metabolism"] = nullptr;
  if (fs::exists(dir / "metabolism.csv")) {
    const CsvTable m = CsvTable::read((dir / "metabolism.csv").string());
    const std::size_t stride = decimationStride(m.rows(), 2001);
    json met = {{"rows", m.rows()}, {"stride", stride}};
    for (const auto& col : m.header()) met[col] = compactSeries(decimate(m.numbers(col), stride), 1.0, 5);
    d["metabolism"] = met;
  }

  // Fig. 9: the literature next to the run's cycle means.
  d["reference"] = readReferenceFlows(opt.referenceCsv.empty() ? defaultReferenceCsvPath() : opt.referenceCsv);
  if (d["reference"]["available"].get<bool>()) {
    std::vector<std::string> ids;
    std::set<std::string> seen;
    for (const auto& rrow : d["reference"]["rows"])
      for (const auto& id : rrow["ids"])
        if (seen.insert(id.get<std::string>()).second) ids.push_back(id.get<std::string>());
    d["figures"]["fig9"] = ids;
  }

  // A scaling run.
  const fs::path sc = dir / "scaling.json";
  d["scaling"] = nullptr;
  if (fs::exists(sc)) {
    json raw = readJsonFile(sc.string(), "a scaling run's results");
    json norm = normalizeScaling(raw);
    norm["file"] = sc.string();
    if (norm["schedulers"].empty())
      d["notes"].push_back("scaling.json holds no per-scheduler arrays of p: no scaling figure");
    d["scaling"] = norm;
  }
  d["scaling_replay"] = nullptr;
  if (!opt.replayDir.empty()) {
    const fs::path rp = fs::path(opt.replayDir) / "scaling.json";
    if (!fs::exists(rp))
      throw OutputError("report: " + rp.string() + " does not exist (is " + opt.replayDir +
                        " the output of `hemoloop scaling --costs`?)");
    json norm = normalizeScaling(readJsonFile(rp.string(), "a replay's results"));
    norm["file"] = rp.string();
    if (norm["schedulers"].empty())
      d["notes"].push_back(rp.string() + " holds no per-scheduler arrays of p: no replay figure");
    d["scaling_replay"] = norm;
  }
  return d;
}

}  // namespace hemoloop::io
