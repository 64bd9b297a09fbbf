// Overrides (model/Overrides.hpp): each path form changes exactly the values it names, units are
// converted and checked against the key's dimension, and every kind of bad override is refused
// with a message naming it. Expectations come from reading models/whole_body.json directly.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "model/ModelLoader.hpp"
#include "model/Overrides.hpp"
#include "support/TestSupport.hpp"

using namespace hemoloop::model;
using nlohmann::json;

namespace {

const std::string kBody = hemoloop::test::sourceDir() + "/models/whole_body.json";

json body() { return parseJsonFile(kBody); }

std::vector<OverrideOp> ops(std::initializer_list<std::pair<OverrideOp::Kind, std::string>> texts) {
  std::vector<OverrideOp> out;
  for (const auto& [k, t] : texts) out.push_back(parseOverride(k, t));
  return out;
}
constexpr auto Set = OverrideOp::Kind::Set;
constexpr auto Scale = OverrideOp::Kind::Scale;

/// The element of `array` whose id is `id`, found without the code under test.
const json& byId(const json& array, const std::string& id) {
  for (const auto& e : array)
    if (e.at("id").get<std::string>() == id) return e;
  throw std::runtime_error("no element " + id);
}

/// The message of the ModelError `f` throws ("" if none).
template <class F>
std::string refusal(F f) {
  try {
    f();
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Overrides, SetByIdChangesThatVesselOnly) {
  const json before = body();
  json doc = before;
  const auto applied = applyOverrides(doc, kBody, ops({{Set, "vessels/34/radius_in=0.35cm"}}));
  ASSERT_EQ(applied.size(), 1u);
  EXPECT_EQ(byId(doc["vessels"], "34")["radius_in"].get<double>(), 0.35);
  EXPECT_EQ(applied[0].path, "vessels/34/radius_in");
  EXPECT_EQ(applied[0].oldValue, byId(before["vessels"], "34")["radius_in"]);
  EXPECT_EQ(applied[0].unit, "cm");
  // Everything else is as in the file: the document differs in that one value.
  json expected = before;
  for (auto& v : expected["vessels"])
    if (v["id"] == "34") v["radius_in"] = 0.35;
  EXPECT_EQ(doc, expected);
}

TEST(Overrides, UnitsAreConvertedToTheFilesUnits) {
  json doc = body();  // length cm, pressure mmHg
  applyOverrides(doc, kBody,
                 ops({{Set, "vessels/34/radius_in=3.5mm"},
                      {Set, "vessels/35/radius_in=0.004m"},
                      {Set, "vessels/36/P0=10kPa"},
                      {Set, "run/period_s=800ms"},
                      {Set, "blood/viscosity_Pa_s=0.004"},
                      {Set, "heart/chambers/lv/E_A=2.5mmHg/ml"},
                      {Set, "vessels/1/wave_speed=6m/s"},
                      {Set, "vessels/37/radius_in=0.3"}}));
  EXPECT_NEAR(byId(doc["vessels"], "34")["radius_in"].get<double>(), 0.35, 1e-15);
  EXPECT_NEAR(byId(doc["vessels"], "35")["radius_in"].get<double>(), 0.4, 1e-15);
  EXPECT_NEAR(byId(doc["vessels"], "36")["P0"].get<double>(), 10000 / 133.322, 1e-12);
  EXPECT_NEAR(doc["run"]["period_s"].get<double>(), 0.8, 1e-15);
  EXPECT_EQ(doc["blood"]["viscosity_Pa_s"].get<double>(), 0.004);
  EXPECT_EQ(doc["heart"]["chambers"]["lv"]["E_A"].get<double>(), 2.5);  // ml is the file's cm^3: the number as typed
  EXPECT_NEAR(byId(doc["vessels"], "1")["wave_speed"].get<double>(), 600.0, 1e-12);
  EXPECT_EQ(byId(doc["vessels"], "37")["radius_in"].get<double>(), 0.3);  // no unit: the file's
}

TEST(Overrides, IntegersStayIntegersAndTextKeysTakeText) {
  json doc = body();
  applyOverrides(doc, kBody, ops({{Set, "run/cycles=50"}, {Set, "numerics/time_stepping=global"}}));
  EXPECT_TRUE(doc["run"]["cycles"].is_number_integer());
  EXPECT_EQ(doc["run"]["cycles"].get<int>(), 50);
  EXPECT_EQ(doc["numerics"]["time_stepping"], "global");
}

TEST(Overrides, WildcardScalesEveryCompartmentOfABed) {
  const json before = body();
  json doc = before;
  const auto applied = applyOverrides(doc, kBody, ops({{Scale, "beds/LV II/*/R=2"}}));
  EXPECT_EQ(applied.size(), 3u);  // arterioles, capillaries, venules; not R_in, not L
  const json& b0 = byId(before["beds"], "LV II");
  const json& b1 = byId(doc["beds"], "LV II");
  for (const char* c : {"arterioles", "capillaries", "venules"}) {
    EXPECT_EQ(b1[c]["R"].get<double>(), 2 * b0[c]["R"].get<double>()) << c;
    EXPECT_EQ(b1[c]["L"], b0[c]["L"]) << c;
  }
  EXPECT_EQ(b1["R_in"], b0["R_in"]);
  EXPECT_EQ(byId(doc["beds"], "LV I"), byId(before["beds"], "LV I"));
}

TEST(Overrides, ElementsMatchByNameWhereNoIdMatches) {
  const json before = body();
  json doc = before;
  applyOverrides(doc, kBody, ops({{Scale, "beds/L PCA II bed/arterioles/R=3"}}));
  EXPECT_EQ(byId(doc["beds"], "M1")["arterioles"]["R"].get<double>(),
            3 * byId(before["beds"], "M1")["arterioles"]["R"].get<double>());
}

TEST(Overrides, SelectorScalesTheArteriesOnly) {
  const json before = body();
  json doc = before;
  const auto applied = applyOverrides(doc, kBody, ops({{Scale, "vessels/*[law=artery]/wave_speed=1.5"}}));
  std::size_t arteries = 0;
  for (std::size_t i = 0; i < before["vessels"].size(); ++i) {
    const json &v0 = before["vessels"][i], &v1 = doc["vessels"][i];
    if (v0["law"] == "artery") {
      ++arteries;
      EXPECT_EQ(v1["wave_speed"].get<double>(), 1.5 * v0["wave_speed"].get<double>()) << v0["id"];
    } else {
      EXPECT_EQ(v1, v0) << v0["id"];
    }
  }
  EXPECT_GT(arteries, 10u);
  EXPECT_EQ(applied.size(), arteries);
}

TEST(Overrides, AppliedInOrder) {
  json doc = body();
  applyOverrides(doc, kBody, ops({{Set, "vessels/34/radius_in=0.3"}, {Scale, "vessels/34/radius_in=2"}}));
  EXPECT_EQ(byId(doc["vessels"], "34")["radius_in"].get<double>(), 0.6);
  doc = body();
  applyOverrides(doc, kBody, ops({{Scale, "vessels/34/radius_in=2"}, {Set, "vessels/34/radius_in=0.3"}}));
  EXPECT_EQ(byId(doc["vessels"], "34")["radius_in"].get<double>(), 0.3);
}

TEST(Overrides, UnknownSegmentsSuggestTheNearestName) {
  json doc = body();
  const auto key = refusal([&] { applyOverrides(doc, kBody, ops({{Set, "vessels/34/radius_inn=0.3"}})); });
  EXPECT_NE(key.find("--set vessels/34/radius_inn=0.3"), std::string::npos) << key;
  EXPECT_NE(key.find("did you mean 'radius_in'"), std::string::npos) << key;
  const auto top = refusal([&] { applyOverrides(doc, kBody, ops({{Set, "vesels/34/radius_in=0.3"}})); });
  EXPECT_NE(top.find("did you mean 'vessels'"), std::string::npos) << top;
  const auto id = refusal([&] { applyOverrides(doc, kBody, ops({{Scale, "beds/LV III/*/R=2"}})); });
  EXPECT_NE(id.find("no element with id or name 'LV III'"), std::string::npos) << id;
  EXPECT_NE(id.find("did you mean 'LV II"), std::string::npos) << id;
  const auto chamber = refusal([&] { applyOverrides(doc, kBody, ops({{Set, "heart/chambers/lvv/E_A=2"}})); });
  EXPECT_NE(chamber.find("did you mean 'lv'"), std::string::npos) << chamber;
  EXPECT_EQ(doc, body()) << "a refused override changes nothing it names";
}

TEST(Overrides, WildcardOrSelectorMatchingNothingIsRefused) {
  json doc = body();
  const auto value = refusal([&] { applyOverrides(doc, kBody, ops({{Scale, "vessels/*[law=arteri]/wave_speed=2"}})); });
  EXPECT_NE(value.find("matches nothing"), std::string::npos) << value;
  EXPECT_NE(value.find("did you mean 'artery'"), std::string::npos) << value;
  const auto key = refusal([&] { applyOverrides(doc, kBody, ops({{Scale, "vessels/*[lwa=artery]/wave_speed=2"}})); });
  EXPECT_NE(key.find("no element of 'vessels' has a key 'lwa'"), std::string::npos) << key;
  EXPECT_NE(key.find("did you mean 'law'"), std::string::npos) << key;
  // A wildcard whose branches all lack the next key: nothing below any bed is called "Rx".
  const auto none = refusal([&] { applyOverrides(doc, kBody, ops({{Scale, "beds/*/*/Rx=2"}})); });
  EXPECT_NE(none.find("has no key 'Rx'"), std::string::npos) << none;
}

TEST(Overrides, UnitOfTheWrongDimensionIsRefused) {
  json doc = body();
  const auto msg = refusal([&] { applyOverrides(doc, kBody, ops({{Set, "vessels/34/radius_in=0.35mmHg"}})); });
  EXPECT_NE(msg.find("--set vessels/34/radius_in=0.35mmHg"), std::string::npos) << msg;
  EXPECT_NE(msg.find("mmHg is a pressure, but this key is a length (in cm in this file)"), std::string::npos) << msg;
  const auto pure = refusal([&] { applyOverrides(doc, kBody, ops({{Set, "numerics/cfl=0.5s"}})); });
  EXPECT_NE(pure.find("s is a time, but this key is a pure number"), std::string::npos) << pure;
  const auto obj = refusal([&] { applyOverrides(doc, kBody, ops({{Set, "heart/chambers/lv=2"}})); });
  EXPECT_NE(obj.find("is an object, not a value"), std::string::npos) << obj;
}

TEST(Overrides, ValueThatMakesTheModelInvalidNamesTheOverride) {
  const auto msg = refusal([&] { loadModelWithOverrides(kBody, ops({{Set, "vessels/34/radius_in=-1"}})); });
  EXPECT_NE(msg.find("/vessels/33/radius_in"), std::string::npos) << msg;
  EXPECT_NE(msg.find("must be > 0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[changed by --set vessels/34/radius_in=-1]"), std::string::npos) << msg;
  // Absurd by the plausibility table (a radius of 50 m), also named.
  const auto absurd = refusal([&] { loadModelWithOverrides(kBody, ops({{Set, "vessels/34/radius_in=1e7"}})); });
  EXPECT_NE(absurd.find("is not a possible vessel radius"), std::string::npos) << absurd;
  EXPECT_NE(absurd.find("[changed by --set vessels/34/radius_in=1e7]"), std::string::npos) << absurd;
  // "nan" is no number: a text, refused by the number it would replace.
  const auto text = refusal([&] { loadModelWithOverrides(kBody, ops({{Set, "vessels/34/radius_in=nan"}})); });
  EXPECT_NE(text.find("is a number [cm]; \"nan\" is not"), std::string::npos) << text;
  // Merely implausible: a warning, naming the override.
  const Model m = loadModelWithOverrides(kBody, ops({{Set, "vessels/34/radius_in=5"}}));
  bool named = false;
  for (const auto& w : m.warnings)
    named = named || w.message.find("[changed by --set vessels/34/radius_in=5]") != std::string::npos;
  EXPECT_TRUE(named) << formatWarnings(m);
}

TEST(Overrides, MalformedSyntaxIsASyntaxError) {
  for (const char* t : {"vessels/34/radius_in", "=0.3", "vessels/34/radius_in=", "vessels//radius_in=1",
                        "vessels/*[law=artery/wave_speed=1", "vessels/34/radius_in=0.3furlong"})
    EXPECT_THROW(parseOverride(Set, t), OverrideSyntaxError) << t;
  EXPECT_THROW(parseOverride(Scale, "vessels/34/radius_in=2cm"), OverrideSyntaxError);
  EXPECT_THROW(parseOverride(Scale, "vessels/34/radius_in=twice"), OverrideSyntaxError);
  const auto op = parseOverride(Set, "vessels/*[law=artery]/wave_speed = 6 m/s");
  EXPECT_EQ(op.path, "vessels/*[law=artery]/wave_speed");
  EXPECT_EQ(op.value.get<double>(), 6.0);
  EXPECT_EQ(op.unit, "m/s");
}

TEST(Overrides, UnitParserKnowsTheDerivedUnits) {
  const auto r = parseUnit("mmHg*s/ml");
  EXPECT_NEAR(r.toSI, 133.322 / 1e-6, 1e-6);
  EXPECT_EQ(r.dimension, (Dimension{1, -4, -1}));
  EXPECT_EQ(parseUnit("cm^3/mmHg").dimension, (Dimension{-1, 4, 2}));
  EXPECT_NEAR(parseUnit("dyn/cm2").toSI, 0.1, 1e-15);
  EXPECT_NEAR(parseUnit("cm^3/dyn/cm2").toSI, 1e-6 / 0.1, 1e-18);  // "dyn/cm2" is one name
  EXPECT_EQ(parseUnit("ms").dimension, (Dimension{0, 0, 1}));
  EXPECT_NEAR(parseUnit("ml/s").toSI, 1e-6, 1e-20);
  EXPECT_THROW(parseUnit("mmHg**s"), std::invalid_argument);
}

TEST(Overrides, HandEditedAndOverriddenModelsAreTheSame) {
  json hand = body();
  for (auto& v : hand["vessels"])
    if (v["id"] == "34") v["radius_in"] = 0.35;
  for (auto& b : hand["beds"])
    if (b["id"] == "M1") b["arterioles"]["R"] = b["arterioles"]["R"].get<double>() * 1.3;
  const Model a = loadModel(hand, kBody);
  const Model b =
      loadModelWithOverrides(kBody, ops({{Set, "vessels/34/radius_in=0.35cm"}, {Scale, "beds/M1/arterioles/R=1.3"}}));
  ASSERT_EQ(a.vessels.size(), b.vessels.size());
  for (std::size_t i = 0; i < a.vessels.size(); ++i) {
    EXPECT_EQ(a.vessels[i].radiusIn, b.vessels[i].radiusIn);
    EXPECT_EQ(a.vessels[i].radiusOut, b.vessels[i].radiusOut);
  }
  ASSERT_EQ(a.beds.size(), b.beds.size());
  for (std::size_t i = 0; i < a.beds.size(); ++i)
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(a.beds[i].c[k].R, b.beds[i].c[k].R);
}

TEST(Overrides, HypertensionScenarioRaisesEveryArteriolarResistanceBy30Percent) {
  const std::string file = hemoloop::test::sourceDir() + "/models/scenarios/hypertension.json";
  const Scenario sc = readScenario(file);
  EXPECT_FALSE(sc.source.empty());
  const json before = body();
  json doc = before;
  const auto applied = applyOverrides(doc, kBody, sc.operations);
  EXPECT_EQ(applied.size(), before["beds"].size());
  for (std::size_t i = 0; i < before["beds"].size(); ++i) {
    const json &b0 = before["beds"][i], &b1 = doc["beds"][i];
    EXPECT_EQ(b1["arterioles"]["R"].get<double>(), 1.3 * b0["arterioles"]["R"].get<double>()) << b0["id"];
    EXPECT_EQ(b1["capillaries"], b0["capillaries"]) << b0["id"];
    EXPECT_EQ(b1["venules"], b0["venules"]) << b0["id"];
  }
  for (const auto& a : applied) EXPECT_EQ(a.origin, "scenario " + file);
  EXPECT_NO_THROW(loadModelWithOverrides(kBody, sc.operations));
}

TEST(Overrides, BadScenarioFilesAreRefusedWithTheirPath) {
  const std::string dir = hemoloop::test::scratchDir("overrides-scenario");
  const std::string file = dir + "/bad.json";
  hemoloop::test::writeFile(file, R"({"description": "x", "operations": [{"scale": "beds/*/arterioles/R", "factr": 2},
    {"set": "run/period_s", "value": 0.8, "unit": "parsec"}]})");
  const auto msg = refusal([&] { readScenario(file); });
  EXPECT_NE(msg.find("/source"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/operations/0/factr"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'factor'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/operations/1/unit"), std::string::npos) << msg;
}

// --- add: a stenosis the built-in body does not declare ---------------------------------------
// The expectation is the loader's own reading of a hand-written "stenoses" entry (as in
// StenosisFileTest): the added element must give the same model, and a bad one the loader's
// message with the add named.

namespace {

json lica(const json& changes = json::object()) {
  json e = {{"id", "lica"}, {"vessel", "11"}, {"position", 0.1}, {"length", 1.0}, {"area_reduction", 0.5}};
  e.update(changes);
  return e;
}

}  // namespace

TEST(Overrides, AddedStenosisIsTheHandWrittenOne) {
  json hand = body();
  hand["stenoses"] = json::array({lica()});
  const Model a = loadModel(hand, kBody);
  // 10 mm is the file's 1 cm; the element is otherwise as written.
  std::vector<AppliedOverride> applied;
  const Model b = loadModelWithOverrides(kBody, {addOperation("stenoses", lica({{"length", "10 mm"}}))}, &applied);
  ASSERT_EQ(b.stenoses.size(), 1u);
  EXPECT_EQ(b.stenoses[0].id, "lica");
  EXPECT_EQ(b.vessels[std::size_t(b.stenoses[0].upstream)].id, "11");
  EXPECT_EQ(b.vessels[std::size_t(b.stenoses[0].downstream)].id, "11_distal");
  EXPECT_DOUBLE_EQ(b.stenoses[0].length, a.stenoses[0].length);
  EXPECT_EQ(b.stenoses[0].areaReduction, 0.5);
  ASSERT_EQ(a.vessels.size(), b.vessels.size());
  for (std::size_t i = 0; i < a.vessels.size(); ++i) {
    EXPECT_EQ(a.vessels[i].id, b.vessels[i].id);
    EXPECT_DOUBLE_EQ(a.vessels[i].length, b.vessels[i].length);
  }
  ASSERT_EQ(applied.size(), 1u);
  EXPECT_EQ(applied[0].path, "stenoses/lica");
  EXPECT_EQ(applied[0].pointer, "/stenoses/0");
  EXPECT_TRUE(applied[0].oldValue.is_null());
  EXPECT_DOUBLE_EQ(applied[0].newValue["length"].get<double>(), 1.0);  // in the file's cm
}

TEST(Overrides, SetAfterAddChangesTheAddedElement) {
  const Model m = loadModelWithOverrides(
      kBody, {addOperation("stenoses", lica()), parseOverride(Set, "stenoses/lica/area_reduction=0.9"),
              parseOverride(Set, "stenoses/lica/length=20mm")});
  ASSERT_EQ(m.stenoses.size(), 1u);
  EXPECT_EQ(m.stenoses[0].areaReduction, 0.9);
  EXPECT_DOUBLE_EQ(m.stenoses[0].length, 0.02);  // SI in the model
}

TEST(Overrides, BadAddedStenosisIsRefusedNamingTheAdd) {
  struct Case {
    json element;
    std::vector<std::string> mentions;
  };
  const std::vector<Case> cases = {
      {lica({{"vessel", "999"}}), {"/stenoses/0/vessel", "unknown vessel id '999'"}},
      {lica({{"position", 1.5}}), {"/stenoses/0/position", "'position' = 1.5 is out of range: must be in (0, 1)"}},
      {lica({{"position", 0}}), {"/stenoses/0/position", "out of range: must be in (0, 1)"}},  // at an end
      {lica({{"position", 1}}), {"/stenoses/0/position", "out of range: must be in (0, 1)"}},
      {lica({{"area_reduction", 1.0}}), {"/stenoses/0/area_reduction", "must be in [0, 0.99]"}},
      {lica({{"area_reduction", -0.1}}), {"/stenoses/0/area_reduction", "out of range"}},
      {lica({{"lenght", 1.0}}), {"unknown key 'lenght'"}},
  };
  for (const auto& c : cases) {
    const auto msg = refusal([&] { loadModelWithOverrides(kBody, {addOperation("stenoses", c.element)}); });
    for (const auto& m : c.mentions) EXPECT_NE(msg.find(m), std::string::npos) << c.element << ": " << msg;
    EXPECT_NE(msg.find("[changed by add stenoses/lica]"), std::string::npos) << msg;
  }
  // The same id twice: the loader's duplicate, the second add named.
  const auto dup = refusal([&] {
    loadModelWithOverrides(kBody,
                           {addOperation("stenoses", lica()), addOperation("stenoses", lica({{"vessel", "12"}}))});
  });
  EXPECT_NE(dup.find("/stenoses/1/id"), std::string::npos) << dup;
  EXPECT_NE(dup.find("duplicate stenosis id 'lica'"), std::string::npos) << dup;
  // Two on one vessel: one per vessel.
  const auto twice = refusal([&] {
    loadModelWithOverrides(kBody, {addOperation("stenoses", lica()), addOperation("stenoses", lica({{"id", "b"}}))});
  });
  EXPECT_NE(twice.find("already has stenosis 'lica'"), std::string::npos) << twice;
  // A number with a unit of the wrong dimension or an unknown unit, refused before loading.
  json doc = body();
  const auto dim = refusal([&] {
    applyOverrides(doc, kBody, {addOperation("stenoses", lica({{"length", "2 mmHg"}}))});
  });
  EXPECT_NE(dim.find("'length': mmHg is a pressure, but this key is a length (in cm in this file)"), std::string::npos)
      << dim;
  EXPECT_NE(dim.find("add stenoses/lica"), std::string::npos) << dim;
  const auto unknown = refusal([&] {
    applyOverrides(doc, kBody, {addOperation("stenoses", lica({{"length", "1 parsec"}}))});
  });
  EXPECT_NE(unknown.find("parsec"), std::string::npos) << unknown;
  const auto pure = refusal([&] {
    applyOverrides(doc, kBody, {addOperation("stenoses", lica({{"area_reduction", "50 cm"}}))});
  });
  EXPECT_NE(pure.find("this key is a pure number"), std::string::npos) << pure;
  EXPECT_FALSE(doc.contains("stenoses") && !doc["stenoses"].empty()) << "a refused add leaves no element behind";
}

TEST(Overrides, AddTakesStenosesOnlyAndElementsWithAnId) {
  try {
    addOperation("vessel", lica());
    ADD_FAILURE() << "no throw";
  } catch (const OverrideSyntaxError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'vessel' cannot be added to"), std::string::npos) << m;
    EXPECT_NE(m.find("stenoses"), std::string::npos) << m;
  }
  EXPECT_THROW(addOperation("stenoses", json::array()), OverrideSyntaxError);
  EXPECT_THROW(addOperation("stenoses", {{"vessel", "11"}}), OverrideSyntaxError);
  // A checkpoint keeps the add as it was given.
  const auto op = addOperation("stenoses", lica(), "scenario x.json");
  const auto back = operationFromJson(operationJson(op));
  EXPECT_EQ(back.kind, OverrideOp::Kind::Add);
  EXPECT_EQ(back.path, "stenoses");
  EXPECT_EQ(back.value, lica());
  EXPECT_EQ(back.text, "add stenoses/lica");
}

TEST(Overrides, ScenarioAddsComeBeforeItsOperations) {
  const std::string dir = hemoloop::test::scratchDir("overrides-scenario-add");
  const std::string good = dir + "/good.json";
  hemoloop::test::writeFile(good, R"({"description": "x", "source": "none: a test scenario",
    "operations": [{"set": "stenoses/lica/area_reduction", "value": 0.75}],
    "add": {"stenoses": [{"id": "lica", "vessel": "11", "length": "1 cm", "area_reduction": 0.5}]}})");
  const Scenario sc = readScenario(good);
  ASSERT_EQ(sc.operations.size(), 2u);
  EXPECT_EQ(sc.operations[0].kind, OverrideOp::Kind::Add);
  EXPECT_EQ(sc.operations[1].kind, OverrideOp::Kind::Set);
  const Model m = loadModelWithOverrides(kBody, sc.operations);
  ASSERT_EQ(m.stenoses.size(), 1u);
  EXPECT_EQ(m.stenoses[0].areaReduction, 0.75);
  // The shipped carotid scenarios: the stenosis their files declare, on the built-in body.
  const std::vector<std::pair<std::string, double>> shipped = {{"carotid_stenosis_50.json", 0.5},
                                                               {"carotid_stenosis_75.json", 0.75}};
  for (const auto& [file, reduction] : shipped) {
    const Model c = loadModelWithOverrides(
        kBody, readScenario(hemoloop::test::sourceDir() + "/models/scenarios/" + file).operations);
    ASSERT_EQ(c.stenoses.size(), 1u) << file;
    EXPECT_EQ(c.stenoses[0].areaReduction, reduction) << file;
    EXPECT_DOUBLE_EQ(c.stenoses[0].length, 0.01) << file;
  }
  const std::string bad = dir + "/bad.json";
  hemoloop::test::writeFile(bad, R"({"description": "x", "source": "none",
    "add": {"stenosis": [{"id": "a"}], "stenoses": [{"vessel": "11"}, 3]}})");
  const auto msg = refusal([&] { readScenario(bad); });
  EXPECT_NE(msg.find("/add/stenosis/0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'stenoses'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/add/stenoses/0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("needs a text \"id\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("/add/stenoses/1"), std::string::npos) << msg;
  const std::string empty = dir + "/empty.json";
  hemoloop::test::writeFile(empty, R"({"description": "x", "source": "none", "add": {}})");
  EXPECT_NE(refusal([&] { readScenario(empty); }).find("/add"), std::string::npos);
}

// --- add: a probe the built-in body does not declare ---------------------------------------
// Every vessel's three sites are in results.h5; probes.csv holds the declared probes only, so a
// user who wants another site there adds it, named by its "name". The expectation is the hand-
// written entry's reading; a probe's vessel that does not exist is the loader's error, the add
// named; an added probe needs a name.
TEST(Overrides, AddedProbeIsTheHandWrittenOne) {
  const json probe = {{"name", "20_mid"}, {"vessel", "20"}, {"x_rel", 0.5}};
  json hand = body();
  hand["probes"].push_back(probe);
  const Model a = loadModel(hand, kBody);
  std::vector<AppliedOverride> applied;
  const Model b = loadModelWithOverrides(kBody, {addOperation("probes", probe)}, &applied);
  ASSERT_EQ(b.probes.size(), a.probes.size());
  EXPECT_EQ(b.probes.back().name, "20_mid");
  EXPECT_EQ(b.probes.back().vessel, a.probes.back().vessel);
  EXPECT_DOUBLE_EQ(b.probes.back().x, a.probes.back().x);
  ASSERT_EQ(applied.size(), 1u);
  EXPECT_EQ(applied[0].path, "probes/20_mid");
  const auto bad = refusal([&] {
    loadModelWithOverrides(kBody, {addOperation("probes", {{"name", "x"}, {"vessel", "999"}, {"x_rel", 0.5}})});
  });
  EXPECT_NE(bad.find("[changed by add probes/x]"), std::string::npos) << bad;
  EXPECT_THROW(addOperation("probes", {{"vessel", "20"}, {"x_rel", 0.5}}), OverrideSyntaxError);
}
