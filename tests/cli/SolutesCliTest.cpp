// `hemoloop run` on a model that declares solutes (docs/transport.md): solutes.csv, summary.json's
// transport, the indicator-dilution check of the issue, and the refusals.
//
// Independent expectations:
//  - Stewart–Hamilton: for an indicator injected upstream of the heart and sampled downstream of
//    it, dose / ∫c dt of the first pass is the flow through the sampling site's cross-section of
//    the whole circulation, i.e. the cardiac output (Stewart 1897, Hamilton 1932); the model's own
//    cardiac output is the mean aortic valve flow that summary.json reports.
//  - A uniform tracer with no sources stays uniform, and the total amount is conserved.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "support/TestSupport.hpp"

using namespace hemoloop::test;
using nlohmann::json;

namespace {

json wholeBodyWith(const json& solutes) {  // the built-in body with `solutes`
  json doc = json::parse(std::ifstream(sourceDir() + "/models/whole_body.json"));
  doc["solutes"] = solutes;
  return doc;
}

std::string writeModel(const std::string& dir, const json& doc) {
  const std::string p = dir + "/model.json";
  writeFile(p, doc.dump());
  return p;
}

json summaryOf(const std::string& dir) { return json::parse(readFile(dir + "/summary.json")); }

}  // namespace

TEST(SolutesCli, IndicatorDilutionScenarioGivesTheCardiacOutput) {
  // models/scenarios/indicator_dilution.json: 10 mg over 1 s into the right radial vein from
  // t = 6 s (the flow is periodic to J < 0.05 after about 6 cycles on this grid), 40 cycles (the
  // first pass at the aortic root appears ~12 s after the injection; the systemic recirculation
  // returns much later).
  const std::string d = scratchDir("solutes/indicator");
  const auto r = runHemoloop("run --scenario '" + sourceDir() + "/models/scenarios/indicator_dilution.json' --out '" +
                             d + "' --dx 0.01 -q");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const json s = summaryOf(d);
  const json& tr = s["transport"];
  // Conservation: the indicator's amount is what was injected (none leaves a closed loop), plus
  // what the flow solver's own non-conservation at the 1D ends made, which is small.
  const json& mb = tr["solutes"]["indicator"]["mass_balance"];
  EXPECT_NEAR(mb["added"].get<double>(), 10.0, 10.0 * 1e-3) << mb.dump();  // the window on whole steps
  EXPECT_LT(mb["relative_error"].get<double>(), 1e-12);
  const double imb = mb["volume_imbalance"].get<double>();
  EXPECT_NEAR(mb["final"].get<double>(), mb["added"].get<double>() + imb, 1e-9 * 10.0);
  EXPECT_LT(std::abs(imb), 1e-3 * 10.0);

  // solutes.csv: long form, every site at every sample; the indicator never below 0.
  const auto csv = readCsv(d + "/solutes.csv");
  ASSERT_EQ(csv.header, (std::vector<std::string>{"probe", "t_s", "solute", "c"}));
  double cMin = INFINITY;
  std::size_t rootRows = 0;
  for (const auto& row : csv.rows) {
    cMin = std::min(cMin, std::strtod(row[3].c_str(), nullptr));
    rootRows += row[0] == "aortic_root";
  }
  EXPECT_GE(cMin, 0.0);
  EXPECT_GT(rootRows, 3000u);  // 40 s every 10 ms

  // Stewart–Hamilton from the first pass against the model's own cardiac output.
  const json& fp = tr["solutes"]["indicator"]["sites"]["aortic_root"];
  ASSERT_TRUE(fp.value("fitted", false)) << fp.dump();
  const double coSH = fp["stewart_hamilton_l_min"].get<double>();
  const double coModel = s["cardiac_output_l_min"].get<double>();
  std::cout << "Stewart–Hamilton " << coSH << " L/min, model " << coModel << " L/min; appearance " << fp["appearance_s"]
            << " s, peak " << fp["peak_s"] << " s, MTT " << fp["mean_transit_s"] << " s\n";
  EXPECT_NEAR(coSH, coModel, 0.05 * coModel);
  // Downstream the first pass arrives later: the femoral artery after the aortic root.
  EXPECT_GT(tr["solutes"]["indicator"]["sites"]["49_mid"]["appearance_s"].get<double>(),
            fp["appearance_s"].get<double>());
}

TEST(SolutesCli, BadSolutesAreRefusedNamingThePath) {
  struct Case {
    json solutes;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {json::array(
           {{{"id", "x"}, {"unit", "mg/L"}, {"sources", json::array({{{"site", {{"vessel", "780"}}}, {"rate", 1}}})}}}),
       "/solutes/0/sources/0/site/vessel"},
      {json::array(
           {{{"id", "x"}, {"unit", "mg/L"}, {"sources", json::array({{{"site", {{"bed", "M1"}}}, {"rate", -1}}})}}}),
       "/solutes/0/sources/0/rate"},
      {json::array({{{"id", "x"}, {"unit", "mg/L"}, {"initial", -2}}}), "/solutes/0/initial"},
      {json::array({{{"id", "x"}, {"unit", "mg/furlong"}}}), "/solutes/0/unit"},
      {json::array({{{"id", "x"}, {"unit", "mg/L"}}, {{"id", "x"}, {"unit", "mg/L"}}}), "duplicate solute id"},
      {json::array({{{"id", "a/b"}, {"unit", "mg/L"}}}), "/solutes/0/id"},  // it names a group in results.h5
      {json::array({{{"id", "x"}, {"unit", "mg/L"}, {"clearance", json::array()}}}), "did you mean 'clearances'"},
      {json::array(
           {{{"id", "x"}, {"unit", "mg/L"}, {"fixed", json::array({{{"site", {{"chamber", "lx"}}}, {"c", 0}}})}}}),
       "/solutes/0/fixed/0/site/chamber"},
      // Extraction fractions: E = 1 (an infinite clearance), E < 0, E > 1, and both forms at once.
      {json::array({{{"id", "x"},
                     {"unit", "mg/L"},
                     {"clearances", json::array({{{"site", {{"bed", "M1"}}}, {"extraction_fraction", 1.0}}})}}}),
       "/solutes/0/clearances/0/extraction_fraction"},
      {json::array({{{"id", "x"},
                     {"unit", "mg/L"},
                     {"clearances", json::array({{{"site", {{"bed", "M1"}}}, {"extraction_fraction", -0.2}}})}}}),
       "/solutes/0/clearances/0/extraction_fraction"},
      {json::array({{{"id", "x"},
                     {"unit", "mg/L"},
                     {"clearances", json::array({{{"site", {{"bed", "M1"}}}, {"extraction_fraction", 1.5}}})}}}),
       "accepted range"},
      {json::array({{{"id", "x"},
                     {"unit", "mg/L"},
                     {"clearances",
                      json::array({{{"site", {{"bed", "M1"}}}, {"extraction_fraction", 0.5}, {"k_per_s", 0.1}}})}}}),
       "exactly one of 'k_per_s'"},
      // Rate tables: times that do not increase, a negative rate, lengths that differ, and both forms.
      {json::array({{{"id", "x"},
                     {"unit", "mg/L"},
                     {"sources", json::array({{{"site", {{"chamber", "rv"}}},
                                               {"rate_table", {{"t_s", {1.0, 3.0, 2.0}}, {"values", {0, 1, 0}}}}}})}}}),
       "/solutes/0/sources/0/rate_table/t_s/2"},
      {json::array({{{"id", "x"},
                     {"unit", "mg/L"},
                     {"sources", json::array({{{"site", {{"chamber", "rv"}}},
                                               {"rate_table", {{"t_s", {1.0, 2.0}}, {"values", {0, -1}}}}}})}}}),
       "/solutes/0/sources/0/rate_table/values/1"},
      {json::array({{{"id", "x"},
                     {"unit", "mg/L"},
                     {"sources", json::array({{{"site", {{"chamber", "rv"}}},
                                               {"rate_table", {{"t_s", {1.0, 2.0, 3.0}}, {"values", {0, 1}}}}}})}}}),
       "same length"},
      {json::array({{{"id", "x"},
                     {"unit", "mg/L"},
                     {"sources", json::array({{{"site", {{"chamber", "rv"}}},
                                               {"rate", 1.0},
                                               {"rate_table", {{"t_s", {1.0, 2.0}}, {"values", {0, 1}}}}}})}}}),
       "either 'rate'"},
  };
  const std::string dir = scratchDir("solutes/bad");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string model =
        writeModel(scratchDir("solutes/bad-model-" + std::to_string(i)), wholeBodyWith(cases[i].solutes));
    const auto r = runHemoloop("validate '" + model + "'");
    EXPECT_EQ(r.exitCode, 1) << cases[i].solutes.dump() << "\n" << r.output;
    EXPECT_NE(r.output.find(cases[i].expect), std::string::npos) << r.output;
  }
  // With the cycle iteration: refused before the run.
  const std::string model =
      writeModel(scratchDir("solutes/bad-iteration"), wholeBodyWith(json::array({{{"id", "x"}, {"unit", "mg/L"}}})));
  const auto r = runHemoloop("run '" + model + "' --out '" + dir + "' --coupling iteration -q --dx 0.01");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("--coupling iteration is not available with solutes"), std::string::npos) << r.output;
}

TEST(SolutesCli, LongTimeReplayAgreesWithTheCoupledRun) {
  // The criterion: bolus arrival curves of the long-time replay within 2 % (peak value
  // and times) of the coupled run over the first 60 s. The indicator scenario on the 1 cm grid,
  // the injection moved to t = 20 s so that it meets a periodic flow (after 20 cycles the cycle
  // changes by J ~ 1e-3; after 6, J < 0.05 only, and that cycle's difference from the periodic
  // state shows at the jugular vein as a 10 % later peak): coupled for 60 cycles (the reference),
  // and coupled for 20 then replayed for 40 s on the 20th cycle's flow. At the scenario's five
  // sampling sites (pulmonary artery, aortic root, radial and femoral arteries, internal jugular
  // vein): appearance time, the first pass's peak value and peak time, all from the middle of the
  // injection. The peak time is the fitted first pass's (the gamma variate's mode): at the aortic
  // root the curve pulsates with every beat and the largest sample lands on one beat or the next
  // (here 38.22 s coupled, 38.90 s replayed, while the fitted peaks are 0.2 % apart;
  // analysis/IndicatorDilution.hpp, and tests/analysis: the fit averages a pulsation out to 2 %).
  json scenario = json::parse(std::ifstream(sourceDir() + "/models/scenarios/indicator_dilution.json"));
  scenario["add"]["solutes"][0]["sources"][0]["start_s"] = 20.0;
  for (auto& op : scenario["operations"])
    if (op["set"] == "run/cycles") op["value"] = 60;
  const std::string sf = scratchDir("solutes/replay-scenario") + "/scenario.json";
  writeFile(sf, scenario.dump());
  const std::string dc = scratchDir("solutes/replay-coupled"), dr = scratchDir("solutes/replay-long");
  auto rc = runHemoloop("run --scenario '" + sf + "' --out '" + dc + "' --dx 0.01 -q");
  ASSERT_EQ(rc.exitCode, 0) << rc.output;
  auto rr =
      runHemoloop("run --scenario '" + sf + "' --out '" + dr + "' --dx 0.01 -q --cycles 20 --transport-duration 40");
  ASSERT_EQ(rr.exitCode, 0) << rr.output;
  const json sc = summaryOf(dc)["transport"], sr = summaryOf(dr)["transport"];
  ASSERT_TRUE(sr.contains("long_time")) << sr.dump();
  EXPECT_NEAR(sr["long_time"]["duration_s"].get<double>(), 40.0, 1e-9);
  const double inj = 20.5;  // the middle of the 1 s injection
  for (const char* site : {"pas", "aortic_root", "40_mid", "49_mid", "90_mid"}) {
    const json& a = sc["solutes"]["indicator"]["sites"][site];
    const json& b = sr["solutes"]["indicator"]["sites"][site];
    // The jugular's curve has crossed the head's beds: it rises smoothly into the recirculation
    // and never falls to 40 % of its peak within the 40 s, so no first pass is separated there;
    // it does not pulsate, so its largest sample is its peak.
    const bool fitted = a.value("fitted", false) && b.value("fitted", false);
    EXPECT_TRUE(fitted || std::string(site) == "90_mid") << site << a.dump() << b.dump();
    std::cout << site << ": coupled appearance " << a["appearance_s"] << " s, largest sample " << a["peak_s"] << " s, "
              << a["peak_c"] << " mg/L, fitted peak " << a.value("fit_peak_s", NAN) << " s, "
              << a.value("fit_peak_c", NAN) << " mg/L; replay " << b["appearance_s"] << ", " << b["peak_s"] << ", "
              << b["peak_c"] << ", " << b.value("fit_peak_s", NAN) << ", " << b.value("fit_peak_c", NAN) << "\n";
    const auto within = [&](const char* key, double offset) {
      const double x = a[key].get<double>() - offset, y = b[key].get<double>() - offset;
      EXPECT_NEAR(y, x, 0.02 * std::abs(x)) << site << " " << key;
    };
    within("appearance_s", inj);
    within("peak_c", 0.0);
    within(fitted ? "fit_peak_s" : "peak_s", inj);
    if (fitted) within("fit_peak_c", 0.0);
  }
  const json& mb = sr["solutes"]["indicator"]["mass_balance"];
  EXPECT_LT(mb["relative_error"].get<double>(), 1e-12);
  std::cout << "replay: " << sr["long_time"].dump() << "\n";
}

TEST(SolutesCli, AnHourOfLongTimeTransportKeepsAUniformTracerUniformAndTheAmountExact) {
  // The long-time criteria: a uniform concentration stays uniform to 1e-12 over an hour of
  // replay, and a bolus (no sinks) keeps its amount to 1e-12 (the replay's volumes are closed, its
  // faces carry what leaves one volume into the next, and nothing is made at the mixing points
  // because the recorded cycle's imbalance is part of its faces).
  const std::string d = scratchDir("solutes/hour");
  const json solutes = json::array(
      {{{"id", "tracer"}, {"unit", "mmol/L"}, {"initial", 1.0}},
       {{"id", "bolus"},
        {"unit", "mg/L"},
        {"sources",
         json::array({{{"site", {{"chamber", "rv"}}}, {"rate", 5.0}, {"start_s", 2.0}, {"duration_s", 1.0}}})}}});
  const std::string model = writeModel(scratchDir("solutes/hour-model"), wholeBodyWith(solutes));
  const auto r = runHemoloop("run '" + model + "' --out '" + d +
                             "' --dx 0.01 -q --cycles 4 --tol 1e-9 --transport-duration 3600 --transport-dx 0.02");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const json s = summaryOf(d);
  const json& tr = s["transport"];
  std::cout << "an hour: " << tr["long_time"].dump() << "\n";
  double cMin = INFINITY, cMax = -INFINITY, last = 0;
  for (const auto& row : readCsv(d + "/solutes.csv").rows)
    if (row[2] == "tracer") {
      const double c = std::strtod(row[3].c_str(), nullptr);
      cMin = std::min(cMin, c), cMax = std::max(cMax, c);
      last = std::strtod(row[1].c_str(), nullptr);
    }
  EXPECT_NEAR(last, 4.0 + 3600.0, 1.0);
  EXPECT_LT(cMax - 1.0, 1e-12);
  EXPECT_LT(1.0 - cMin, 1e-12);
  const json& mb = tr["solutes"]["bolus"]["mass_balance"];
  EXPECT_LT(mb["relative_error"].get<double>(), 1e-12);
  // Over the replay the amount moves only by the 4 computed cycles' imbalance: compare the end to
  // the start of the replay through the balance's terms.
  EXPECT_NEAR(mb["final"].get<double>(), mb["added"].get<double>() + mb["volume_imbalance"].get<double>(),
              1e-12 * mb["added"].get<double>());
}

TEST(SolutesCli, BloodAgeScenarioGrowsAlongTheFlow) {
  // models/scenarios/blood_age.json, 10 minutes of long-time transport. At the (nearly) periodic state the age, the
  // time since the blood left the pulmonary capillaries, grows along the flow in every bed (arterioles < capillaries <
  // venules: each compartment adds its volume over its flow) and exceeds the left ventricle's, which feeds them.
  const std::string d = scratchDir("solutes/blood-age");
  const auto r = runHemoloop("run --scenario '" + sourceDir() + "/models/scenarios/blood_age.json' --out '" + d +
                             "' --dx 0.01 -q --transport-duration 600");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const json tr = summaryOf(d)["transport"];
  EXPECT_NEAR(tr["long_time"]["duration_s"].get<double>(), 600.0, 1e-9);
  const json& end = tr["solutes"]["age"]["end_concentration"];
  const double lv = end["chambers"]["lv"].get<double>();
  EXPECT_GT(lv, 0.0);
  ASSERT_EQ(end["beds"].size(), 27u);
  for (const auto& [bed, c] : end["beds"].items()) {
    EXPECT_GT(c["arterioles"].get<double>(), lv) << bed;
    EXPECT_GT(c["capillaries"].get<double>(), c["arterioles"].get<double>()) << bed;
    EXPECT_GT(c["venules"].get<double>(), c["capillaries"].get<double>()) << bed;
  }
  std::cout << "blood age after 600 s: lv " << lv << " s, right atrium " << end["chambers"]["ra"] << " s\n";
}

TEST(SolutesCli, TheModelKeyGivesTheLongTimeDuration) {
  // run.transport_duration_s is the default of --transport-duration, and the flag wins.
  json doc = wholeBodyWith(json::array({{{"id", "tracer"}, {"unit", "mmol/L"}, {"initial", 1.0}}}));
  doc["run"]["transport_duration_s"] = 3.0;
  const std::string model = writeModel(scratchDir("solutes/key-model"), doc);
  const std::string d = scratchDir("solutes/key");
  const auto r = runHemoloop("run '" + model + "' --out '" + d + "' --dx 0.01 -q --cycles 2");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NEAR(summaryOf(d)["transport"]["long_time"]["duration_s"].get<double>(), 3.0, 1e-9);
  const std::string d1 = scratchDir("solutes/key-flag");
  const auto r1 = runHemoloop("run '" + model + "' --out '" + d1 + "' --dx 0.01 -q --cycles 2 --transport-duration 1");
  ASSERT_EQ(r1.exitCode, 0) << r1.output;
  EXPECT_NEAR(summaryOf(d1)["transport"]["long_time"]["duration_s"].get<double>(), 1.0, 1e-9);
  // Without solutes the key is refused by name.
  json plain = json::parse(std::ifstream(sourceDir() + "/models/whole_body.json"));
  plain["run"]["transport_duration_s"] = 3.0;
  const std::string m2 = writeModel(scratchDir("solutes/key-plain-model"), plain);
  const auto r2 =
      runHemoloop("run '" + m2 + "' --out '" + scratchDir("solutes/key-plain") + "' --dx 0.01 -q --cycles 1");
  EXPECT_EQ(r2.exitCode, 2) << r2.output;
  EXPECT_NE(r2.output.find("run.transport_duration_s"), std::string::npos) << r2.output;
}

TEST(SolutesCli, MeanTransitTimesTheCardiacOutputIsTheCentralBloodVolume) {
  // Meier & Zierler 1954: for an indicator injected where the whole flow Q passes and sampled
  // where it passes again, Q times the mean transit time is the volume between the two sites. The
  // whole cardiac output passes the right atrium and the aortic root: injected into the (well-mixed)
  // right atrium, sampled at the aortic root, CO·MTT must be the volume of the four chambers and
  // the pulmonary compartments (their mean over the cycle, from heart.csv and the model's V0 + C P),
  // the "within 5 %". The injection into the arm's radial vein of the shipped scenario
  // does not fit the relation: the arm's veins carry only the arm's flow.
  json doc = json::parse(std::ifstream(sourceDir() + "/models/whole_body.json"));
  doc["solutes"] = json::array(
      {{{"id", "indicator"},
        {"unit", "mg/L"},
        {"sources",
         json::array({{{"site", {{"chamber", "ra"}}}, {"rate", 10.0}, {"start_s", 6.0}, {"duration_s", 1.0}}})}}});
  const std::string d = scratchDir("solutes/central-volume");
  const std::string model = writeModel(d, doc);
  const auto r = runHemoloop("run '" + model + "' --out '" + d +
                             "/out' --dx 0.01 -q --cycles 6 --tol 1e-9 --transport-duration 34");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const json s = summaryOf(d + "/out");
  const json& fp = s["transport"]["solutes"]["indicator"]["sites"]["aortic_root"];
  ASSERT_TRUE(fp.value("fitted", false)) << fp.dump();
  const double co = s["cardiac_output_l_min"].get<double>() / 60.0 * 1e3;  // ml/s
  const double mtt = fp["mean_transit_s"].get<double>();
  // The central volume over the last computed cycle (heart.csv: chambers in m³, pulmonary in Pa).
  const auto heart = readCsv(d + "/out/heart.csv");
  auto col = [&](const std::string& name) {
    const auto it = std::find(heart.header.begin(), heart.header.end(), name);
    EXPECT_NE(it, heart.header.end()) << name;
    const std::size_t k = std::size_t(it - heart.header.begin());
    double sum = 0;
    for (const auto& row : heart.rows) sum += std::strtod(row[k].c_str(), nullptr);
    return sum / double(heart.rows.size());
  };
  double V = 0;
  for (const char* c : {"ra", "rv", "la", "lv"}) V += col(std::string("V_") + c + "_m3") * 1e6;
  for (const auto& c : doc["heart"]["pulmonary"]["compartments"])  // ml and ml/mmHg in the file
    V += c["V0"].get<double>() + c["C"].get<double>() * col("P_pulm_" + c["id"].get<std::string>() + "_Pa") / 133.322;
  std::cout << "CO " << co << " ml/s x MTT " << mtt << " s = " << co * mtt << " ml; chambers and lungs " << V
            << " ml\n";
  EXPECT_NEAR(co * mtt, V, 0.05 * V);
}

TEST(SolutesCli, ARateTableDeliversItsIntegral) {
  // A source given as a table (piecewise linear, zero outside its span): a ramp up, a plateau and
  // a ramp down into the right ventricle, 0 → 6 mg/s over 0.5 s, 6 mg/s for 0.5 s, down to 0 over
  // 0.5 s. It delivers the table's trapezoidal integral, 0.5·3 + 0.5·6 + 0.5·3 = 6 mg. The
  // transport samples the rate at each coupling step's start (Δt 0.5 ms), a left Riemann sum of
  // a piecewise-linear function that is zero at both ends: exact on every linear piece up to
  // Δt²/2 times the slope change at each of the three kinks (≤ 3 · 12 mg/s² · (5e-4 s)² / 2 ≈
  // 5e-6 mg), so 1e-5 relative bounds it. Summary: the table as given, the first pass timed
  // from the table's centroid (symmetric: 1.5 s).
  const std::string d = scratchDir("solutes/table");
  const json solutes = json::array(
      {{{"id", "dye"},
        {"unit", "mg/L"},
        {"sources",
         json::array({{{"site", {{"chamber", "rv"}}},
                       {"rate_table", {{"t_s", {0.75, 1.25, 1.75, 2.25}}, {"values", {0.0, 6.0, 6.0, 0.0}}}}}})}}});
  const std::string model = writeModel(scratchDir("solutes/table-model"), wholeBodyWith(solutes));
  const auto r = runHemoloop("run '" + model + "' --out '" + d + "' --dx 0.01 -q --cycles 3 --tol 1e-9");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const json tr = summaryOf(d)["transport"]["solutes"]["dye"];
  EXPECT_NEAR(tr["mass_balance"]["added"].get<double>(), 6.0, 1e-5 * 6.0) << tr["mass_balance"].dump();
  EXPECT_LT(tr["mass_balance"]["relative_error"].get<double>(), 1e-12);
  ASSERT_EQ(tr["sources"].size(), 1u);
  EXPECT_EQ(tr["sources"][0]["rate_table"]["values"], json({0.0, 6.0, 6.0, 0.0}));
  EXPECT_FALSE(tr["sources"][0].contains("rate"));
  // The right atrium upstream of the source sees nothing until the dye has been round the body.
  EXPECT_LT(tr["sites"]["ra"].value("peak_c", 0.0), 1e-3 * tr["sites"]["pas"]["peak_c"].get<double>());
}
