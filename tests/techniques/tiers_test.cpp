// Tier files: the built-in tiers on capable and less capable devices, provenance of every value,
// overrides, and each kind of bad input (the message names the file, line and pass.key).
#include <squall/techniques/tiers.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

using namespace squall::techniques;
using squall::Error;
using squall::rhi::Capabilities;

namespace {

const std::string kData = std::string(SQUALL_TEST_DATA_DIR) + "/tiers/";

Capabilities allCaps() {
  Capabilities c;
  c.compute = c.geometryShader = c.drawIndirect = c.multiDrawIndirect = c.drawIndirectFirstInstance = true;
  c.indirectIndexOffset = c.storageBuffers = c.vertexStores = c.fragmentStores = c.timestamps = true;
  c.textureLayerRanges = true;
  return c;
}

Capabilities noGeometryShader() {
  Capabilities c = allCaps();
  c.geometryShader = false;
  return c;
}

// The schema of the test files: every type, choices with and without needs. Kept apart from
// frameSchema() so these tests do not change when the passes add keys.
const TierSchema& testSchema() {
  static const TierSchema s = [] {
    TierSchema t;
    t.addInt("shadow", "size", 256, 8192, "texels");
    t.addBool("shadow", "soft", "filtered");
    t.addFloat("shadow", "distance", 10, 2000, "metres");
    t.addEnum("rain", "draw",
              {{.name = "geometry-shader", .needs = {"geometryShader"}},
               {.name = "instanced", .needs = {"storageBuffers"}},
               {.name = "compute-sprites", .needs = {"compute"}}},
              "how drops are drawn");
    t.addInt("rain", "drops", 0, 1000000, "drops");
    return t;
  }();
  return s;
}

// The line of the built-in tier `name` whose text starts with `prefix` (1-based).
int lineOf(std::string_view name, std::string_view prefix) {
  const std::string_view text = builtinTierText(name);
  int line = 1;
  for (size_t at = 0; at < text.size(); ++line) {
    const size_t end = std::min(text.find('\n', at), text.size());
    if (text.substr(at, end - at).starts_with(prefix)) return line;
    at = end + 1;
  }
  return -1;
}

// The message of the squall::Error that f throws ("" and a failure if it throws none).
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no squall::Error";
  return "";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The built-in tiers.

TEST(Tiers, BuiltinTiersAreCurrentGenAndNextGen) {
  const auto names = builtinTiers();
  EXPECT_NE(std::find(names.begin(), names.end(), "current-gen"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "next-gen"), names.end());
  EXPECT_EQ(describeTier("next-gen").inherits, "current-gen");
  EXPECT_EQ(describeTier("current-gen").inherits, "");
  EXPECT_FALSE(describeTier("current-gen").description.empty());
  const std::string list = formatTierList();
  EXPECT_NE(list.find("next-gen"), std::string::npos) << list;
  EXPECT_NE(list.find("(inherits current-gen)"), std::string::npos) << list;
}

// No defaults in code: the root tier itself gives every key the frame declares.
TEST(Tiers, CurrentGenGivesEveryFrameKey) {
  const ResolvedTier t = resolveTier(frameSchema(), "current-gen", {}, allCaps());
  ASSERT_EQ(t.settings.size(), frameSchema().keys().size());
  for (const auto& s : t.settings) {
    EXPECT_EQ(s.source, TierSource::Tier) << s.name();
    EXPECT_TRUE(s.origin.starts_with("tiers/current-gen.toml:")) << s.name() << ": " << s.origin;
  }
}

TEST(Tiers, BuiltinValuesOnACapableDevice) {
  const ResolvedTier cur = resolveTier(frameSchema(), "current-gen", {}, allCaps());
  EXPECT_EQ(cur.getInt("shadow", "size"), 2048);
  EXPECT_EQ(cur.getInt("shadow", "cascades"), 2);
  EXPECT_EQ(cur.getFloat("shadow", "distance"), 150.0);
  EXPECT_EQ(cur.getEnum("lighting", "resolution"), "half");
  EXPECT_EQ(cur.getEnum("rain", "draw"), "geometry-shader");
  EXPECT_EQ(cur.getInt("rain", "max_drops"), 100000);

  const ResolvedTier next = resolveTier(frameSchema(), "next-gen", {}, allCaps());
  EXPECT_EQ(next.getInt("shadow", "size"), 4096);
  EXPECT_EQ(next.getInt("shadow", "cascades"), 4);
  EXPECT_EQ(next.getFloat("shadow", "distance"), 300.0);
  EXPECT_EQ(next.getEnum("lighting", "resolution"), "full");
  EXPECT_EQ(next.getEnum("rain", "draw"), "instanced");
  EXPECT_EQ(next.getInt("rain", "max_drops"), 320000);
  EXPECT_EQ(next.setting("rain", "draw").source, TierSource::Tier);
  EXPECT_EQ(next.files, (std::vector<std::string>{"tiers/next-gen.toml", "tiers/current-gen.toml"}));
}

TEST(Tiers, NoGeometryShaderFallsBackToInstancedRain) {
  const ResolvedTier t = resolveTier(frameSchema(), "current-gen", {}, noGeometryShader());
  const TierSetting& draw = t.setting("rain", "draw");
  EXPECT_EQ(t.getEnum("rain", "draw"), "instanced");
  EXPECT_EQ(draw.source, TierSource::Fallback);
  EXPECT_NE(draw.origin.find("device lacks geometryShader: geometry-shader -> instanced"), std::string::npos) << draw.origin;
  EXPECT_NE(draw.origin.find("tiers/current-gen.toml:" + std::to_string(lineOf("current-gen", "draw ="))),
            std::string::npos)
      << draw.origin;
  // next-gen draws instanced anyway: nothing to fall back from.
  const ResolvedTier next = resolveTier(frameSchema(), "next-gen", {}, noGeometryShader());
  EXPECT_EQ(next.setting("rain", "draw").source, TierSource::Tier);
}

// A device with neither geometry shaders nor storage buffers cannot run current-gen's rain at all.
TEST(Tiers, FallbackThatNeedsWhatTheDeviceLacksIsAnError) {
  Capabilities bare;
  const std::string m = errorOf([&] { resolveTier(frameSchema(), "current-gen", {}, bare); });
  EXPECT_NE(m.find("tiers/current-gen.toml:" + std::to_string(lineOf("current-gen", "draw ="))), std::string::npos) << m;
  EXPECT_NE(m.find("rain.draw"), std::string::npos) << m;
  EXPECT_NE(m.find("storageBuffers"), std::string::npos) << m;
}

TEST(Tiers, NextGenInheritedValuesComeFromCurrentGen) {
  const ResolvedTier t = resolveTier(frameSchema(), "next-gen", {}, allCaps());
  const TierSetting& op = t.setting("tonemap", "operator");
  EXPECT_EQ(op.source, TierSource::BaseTier);
  EXPECT_EQ(op.origin, "tiers/current-gen.toml:" + std::to_string(lineOf("current-gen", "operator =")));
  const TierSetting& size = t.setting("shadow", "size");
  EXPECT_EQ(size.source, TierSource::Tier);
  EXPECT_EQ(size.origin, "tiers/next-gen.toml:" + std::to_string(lineOf("next-gen", "size =")));
}

TEST(Tiers, OverrideWins) {
  const ResolvedTier t =
      resolveTier(frameSchema(), "next-gen", {"shadow.size=1024", "lighting.resolution=half", "shadow.size=512"}, allCaps());
  EXPECT_EQ(t.getInt("shadow", "size"), 512);  // the later --set wins
  EXPECT_EQ(t.setting("shadow", "size").source, TierSource::Override);
  EXPECT_EQ(t.setting("shadow", "size").origin, "--set shadow.size=512");
  EXPECT_EQ(t.getEnum("lighting", "resolution"), "half");
  EXPECT_EQ(t.setting("lighting", "resolution").source, TierSource::Override);
  EXPECT_EQ(resolveTier(frameSchema(), "current-gen", {"output.exposure=1.5"}, allCaps()).getFloat("output", "exposure"), 1.5);
}

// An explicit choice is not silently replaced: the device must be able to run it.
TEST(Tiers, OverrideNeedingAMissingCapabilityIsAnError) {
  const std::string m = errorOf([] { resolveTier(frameSchema(), "next-gen", {"rain.draw=geometry-shader"}, noGeometryShader()); });
  EXPECT_NE(m.find("--set rain.draw"), std::string::npos) << m;
  EXPECT_NE(m.find("geometryShader"), std::string::npos) << m;
}

TEST(Tiers, FormatShowsEverySettingWithSourceAndOrigin) {
  const std::string table = formatResolvedTier(resolveTier(frameSchema(), "next-gen", {"shadow.size=1024"}, noGeometryShader()));
  EXPECT_NE(table.find("pass.key"), std::string::npos) << table;
  for (const auto& k : frameSchema().keys()) EXPECT_NE(table.find(k.name()), std::string::npos) << k.name();
  EXPECT_NE(table.find("override"), std::string::npos) << table;
  EXPECT_NE(table.find("base tier"), std::string::npos) << table;
  EXPECT_NE(table.find("tiers/current-gen.toml:"), std::string::npos) << table;
  EXPECT_NE(table.find("300.0"), std::string::npos) << table;  // a float reads as a float
}

TEST(Tiers, AccessorsCheckKeyAndType) {
  const ResolvedTier t = resolveTier(frameSchema(), "current-gen", {}, allCaps());
  EXPECT_THROW(t.getInt("shadow", "distance"), Error);  // a float
  EXPECT_THROW(t.getFloat("shadow", "size"), Error);    // an int
  EXPECT_THROW(t.getBool("rain", "draw"), Error);
  EXPECT_THROW(t.getEnum("shadow", "nosuch"), Error);
  EXPECT_THROW(t.getInt("nosuch", "size"), Error);
}

// ---------------------------------------------------------------------------------------------
// Tier files on disk.

TEST(Tiers, PathInheritsByRelativePath) {
  const ResolvedTier t = resolveTier(testSchema(), kData + "child.toml", {}, allCaps());
  EXPECT_EQ(t.description, "test child");
  EXPECT_EQ(t.getInt("shadow", "size"), 4096);
  EXPECT_EQ(t.setting("shadow", "size").source, TierSource::Tier);
  EXPECT_TRUE(t.setting("shadow", "size").origin.ends_with("child.toml:4")) << t.setting("shadow", "size").origin;
  EXPECT_EQ(t.getBool("shadow", "soft"), true);
  EXPECT_EQ(t.setting("shadow", "soft").source, TierSource::BaseTier);
  EXPECT_TRUE(t.setting("shadow", "soft").origin.ends_with("base.toml:6")) << t.setting("shadow", "soft").origin;
  EXPECT_EQ(t.getFloat("shadow", "distance"), 150.0);  // an integer in the file is fine for a float
}

struct BadTier {
  const char* file;  // the tier asked for
  const char* at;    // the file:line the message must name (it may be a tier that file inherits)
  const char* key;   // and what else it must name
  Capabilities caps;
};

class TiersBadInput : public ::testing::TestWithParam<BadTier> {};

TEST_P(TiersBadInput, ErrorNamesFileLineAndKey) {
  const BadTier& b = GetParam();
  const std::string m = errorOf([&] { resolveTier(testSchema(), kData + b.file, {}, b.caps); });
  EXPECT_NE(m.find(std::string(b.at) + ": "), std::string::npos) << m;
  EXPECT_NE(m.find(b.key), std::string::npos) << m;
}

INSTANTIATE_TEST_SUITE_P(
    Tiers, TiersBadInput,
    ::testing::Values(BadTier{"unknown_pass.toml", "unknown_pass.toml:4", "shdow.size", allCaps()},
                      BadTier{"unknown_key.toml", "unknown_key.toml:4", "shadow.sise", allCaps()},
                      BadTier{"wrong_type.toml", "wrong_type.toml:4", "shadow.size", allCaps()},
                      BadTier{"float_for_int.toml", "float_for_int.toml:4", "shadow.size", allCaps()},
                      BadTier{"out_of_range.toml", "out_of_range.toml:4", "shadow.size = 70000 is outside [256, 8192]", allCaps()},
                      BadTier{"float_out_of_range.toml", "float_out_of_range.toml:4", "shadow.distance", allCaps()},
                      BadTier{"bool_wrong_type.toml", "bool_wrong_type.toml:4", "shadow.soft", allCaps()},
                      BadTier{"unknown_choice.toml", "unknown_choice.toml:4", "rain.draw", allCaps()},
                      BadTier{"bad_fallback.toml", "bad_fallback.toml:4", "rain.draw", allCaps()},
                      BadTier{"fallback_on_int.toml", "fallback_on_int.toml:4", "shadow.size", allCaps()},
                      BadTier{"unknown_field.toml", "unknown_field.toml:4", "rain.draw", allCaps()},
                      BadTier{"no_value.toml", "no_value.toml:4", "rain.draw", allCaps()},
                      BadTier{"syntax_error.toml", "syntax_error.toml:4", "", allCaps()},
                      BadTier{"top_level_key.toml", "top_level_key.toml:3", "\"size\"", allCaps()},
                      BadTier{"description_type.toml", "description_type.toml:2", "description", allCaps()},
                      BadTier{"needs_missing.toml", "needs_missing.toml:4", "rain.draw = \"geometry-shader\" needs geometryShader",
                              noGeometryShader()},
                      BadTier{"fallback_needs_missing.toml", "fallback_needs_missing.toml:4", "rain.draw",
                              [] {
                                Capabilities c = noGeometryShader();
                                c.compute = false;
                                return c;
                              }()},
                      BadTier{"inherits_missing_file.toml", "inherits_missing_file.toml:1", "inherits", allCaps()},
                      BadTier{"inherits_missing_builtin.toml", "inherits_missing_builtin.toml:1", "inherits", allCaps()},
                      BadTier{"cycle_a.toml", "cycle_b.toml:1", "inherits", allCaps()},  // a -> b -> a: b closes it
                      BadTier{"cycle_self.toml", "cycle_self.toml:1", "inheritance cycle", allCaps()},
                      BadTier{"bad_parent.toml", "out_of_range.toml:4", "shadow.size", allCaps()}),
    [](const ::testing::TestParamInfo<BadTier>& info) {
      std::string name = info.param.file;
      return name.substr(0, name.find('.'));
    });

// The cycle a -> b -> a is reported where b inherits a, with both files named.
TEST(Tiers, CycleNamesEveryFileInIt) {
  const std::string m = errorOf([] { resolveTier(testSchema(), kData + "cycle_a.toml", {}, allCaps()); });
  EXPECT_NE(m.find("cycle_a.toml -> "), std::string::npos) << m;
  EXPECT_NE(m.find("cycle_b.toml -> "), std::string::npos) << m;
}

TEST(Tiers, FrameTierFileOutOfRangeNamesFileLineAndKey) {
  const std::string m = errorOf([] { resolveTier(frameSchema(), kData + "frame_out_of_range.toml", {}, allCaps()); });
  EXPECT_NE(m.find("frame_out_of_range.toml:4: shadow.size = 70000 is outside [256, 8192]"), std::string::npos) << m;
}

TEST(Tiers, MissingKeyNamesFileAndKey) {
  const std::string m = errorOf([] { resolveTier(testSchema(), kData + "missing_key.toml", {}, allCaps()); });
  EXPECT_NE(m.find("missing_key.toml"), std::string::npos) << m;
  EXPECT_NE(m.find("shadow.distance"), std::string::npos) << m;
  EXPECT_EQ(m.find("shadow.size"), std::string::npos) << m;  // given
}

// A key the frame declares that current-gen does not give is an error, whatever inherits it.
TEST(Tiers, SchemaKeyMissingFromEveryTierIsAnError) {
  TierSchema s = frameSchema();
  s.addInt("clouds", "layers", 1, 8, "cloud layers");
  const std::string m = errorOf([&] { resolveTier(s, "next-gen", {}, allCaps()); });
  EXPECT_NE(m.find("tiers/next-gen.toml"), std::string::npos) << m;
  EXPECT_NE(m.find("clouds.layers"), std::string::npos) << m;
}

TEST(Tiers, UnknownTierIsAnError) {
  EXPECT_NE(errorOf([] { resolveTier(frameSchema(), "last-gen", {}, allCaps()); }).find("last-gen"), std::string::npos);
  EXPECT_NE(errorOf([] { resolveTier(frameSchema(), kData + "nope.toml", {}, allCaps()); }).find("nope.toml"),
            std::string::npos);
  EXPECT_THROW(builtinTierText("last-gen"), Error);
}

// ---------------------------------------------------------------------------------------------
// --set

struct BadOverride {
  const char* set;
  const char* message;  // what the message must contain
};

class TiersBadOverride : public ::testing::TestWithParam<BadOverride> {};

TEST_P(TiersBadOverride, ErrorNamesTheOverride) {
  const std::string m = errorOf([&] { resolveTier(testSchema(), kData + "base.toml", {GetParam().set}, allCaps()); });
  EXPECT_NE(m.find(GetParam().message), std::string::npos) << m;
}

INSTANTIATE_TEST_SUITE_P(Tiers, TiersBadOverride,
                         ::testing::Values(BadOverride{"shadow.size", "--set shadow.size: expected pass.key=value"},
                                           BadOverride{"shadowsize=1", "--set shadowsize=1: expected pass.key=value"},
                                           BadOverride{"shadow.size=", "--set shadow.size: \"\" is not an integer"},
                                           BadOverride{"shadow.size=abc", "--set shadow.size: \"abc\" is not an integer"},
                                           BadOverride{"shadow.size=1024.5", "--set shadow.size: \"1024.5\" is not an integer"},
                                           BadOverride{"shadow.size=99999999999999999999", "--set shadow.size"},
                                           BadOverride{"shadow.size=70000", "--set shadow.size: 70000 is outside [256, 8192]"},
                                           BadOverride{"shadow.soft=yes", "--set shadow.soft: \"yes\" is not true or false"},
                                           BadOverride{"shadow.distance=nan", "--set shadow.distance: nan is outside"},
                                           BadOverride{"shadow.distance=1e9", "--set shadow.distance"},
                                           BadOverride{"rain.draw=sprites", "--set rain.draw: \"sprites\" is not one of"},
                                           BadOverride{"nosuch.key=1", "--set nosuch.key: no pass \"nosuch\""},
                                           BadOverride{"shadow.nosuch=1", "--set shadow.nosuch: \"nosuch\" is not a key"}));

TEST(Tiers, OverrideValuesParsePerType) {
  const ResolvedTier t = resolveTier(testSchema(), kData + "base.toml",
                                     {"shadow.soft=false", "shadow.distance=12.5", "rain.draw=compute-sprites", "rain.drops=0"},
                                     allCaps());
  EXPECT_EQ(t.getBool("shadow", "soft"), false);
  EXPECT_EQ(t.getFloat("shadow", "distance"), 12.5);
  EXPECT_EQ(t.getEnum("rain", "draw"), "compute-sprites");
  EXPECT_EQ(t.getInt("rain", "drops"), 0);
}

// ---------------------------------------------------------------------------------------------
// The schema

TEST(Tiers, CapabilityByName) {
  Capabilities c;
  c.geometryShader = true;
  EXPECT_EQ(capabilityByName(c, "geometryShader"), true);
  EXPECT_EQ(capabilityByName(c, "compute"), false);
  EXPECT_EQ(capabilityByName(c, "textureLayerRanges"), false);
  EXPECT_EQ(capabilityByName(c, "geometryShaders"), std::nullopt);
}

TEST(Tiers, SchemaDeclarationMistakesAreErrors) {
  TierSchema s;
  s.addInt("shadow", "size", 256, 8192, "");
  EXPECT_NE(errorOf([&] { s.addInt("shadow", "size", 1, 2, ""); }).find("shadow.size"), std::string::npos);
  EXPECT_NE(errorOf([&] { s.addInt("shadow", "taps", 9, 1, ""); }).find("shadow.taps"), std::string::npos);
  EXPECT_NE(errorOf([&] { s.addEnum("rain", "draw", {}, ""); }).find("rain.draw"), std::string::npos);
  const std::string m =
      errorOf([&] { s.addEnum("rain", "draw", {{.name = "geometry-shader", .needs = {"geometryShaders"}}}, ""); });
  EXPECT_NE(m.find("rain.draw"), std::string::npos) << m;
  EXPECT_NE(m.find("geometryShaders"), std::string::npos) << m;
  EXPECT_THROW(s.addEnum("rain", "draw", {{.name = "a"}, {.name = "a"}}, ""), Error);
  EXPECT_THROW(s.addBool("Rain", "on", ""), Error);
  EXPECT_THROW(s.addFloat("fog", "density", 1, 0, ""), Error);
  EXPECT_EQ(s.keys().size(), 1u);  // nothing half-declared was kept
}
