// Scene files and the planner: every shipped scene loads and plans; bad files
// are rejected with messages that name the key, the value and the range.

#include <algorithm>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/kernels/registry.hpp>
#include <shearbench/formats/scene_file.hpp>
#include <shearbench/runs/plan.hpp>

namespace shearbench {
namespace {

const std::filesystem::path kScenes = std::filesystem::path(SHEARBENCH_SOURCE_DIR) / "suite" / "scenes";

TEST(ShippedScenes, EveryOneLoadsAndPlans) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kScenes)) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    const Scene scene = load_scene(entry.path());
    EXPECT_EQ(scene.name + ".toml", entry.path().filename().string());
    const Plan plan = make_plan(scene, {}, {});
    EXPECT_FALSE(plan.kernel.empty());
    EXPECT_LT(plan.dt, plan.stability_limit);
    EXPECT_GE(plan.steps_per_contact, 50.0);
    ++count;
  }
  EXPECT_GE(count, 15);
}

TEST(ShippedScenes, PaperBoxesHaveTheirRestitution) {
  const Scene scene = load_scene(kScenes / "paper-108-phi0.463-e0.8.toml");
  ASSERT_EQ(scene.kind, SceneKind::shear);
  const ShearScene& s = scene.shear;
  const double ratio = std::sqrt(s.mass * s.law.stiffness) / s.law.dashpot;
  EXPECT_NEAR(reference::series_collision(ratio).restitution, 0.8, 1e-12);
  EXPECT_EQ(s.particles, 108u);
  EXPECT_EQ(s.volume_fraction, 0.463);
}

const char* kGood = R"(
name = "t"
kind = "shear"
[particles]
count = 108
volume_fraction = 0.5
[contact]
stiffness = 1.0
ratio = 0.3
[flow]
shear_rate = 0.01
[time]
dt = 0.02
steps = 100
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// Refused by the parser or, for a shear scene, by its one validation.
void expect_rejected(const std::string& text, const std::string& expected) {
  try {
    const Scene scene = parse_scene(text, "bad.toml");
    if (scene.kind == SceneKind::shear) (void)checked_shear_scene(scene);
    ADD_FAILURE() << "accepted; expected an error containing: " << expected;
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(expected), std::string::npos) << message;
    EXPECT_NE(message.find("bad.toml"), std::string::npos) << message;
  }
}

TEST(SceneFile, AGoodFileLoads) {
  const Scene scene = parse_scene(kGood, "good.toml");
  EXPECT_EQ(scene.shear.particles, 108u);
  EXPECT_NEAR(scene.shear.law.dashpot, 1.0 / 0.3, 1e-15);
  EXPECT_EQ(scene.output, "runs/t");
}

TEST(SceneFile, RejectsUnknownKeysNamingThemAndTheAllowedOnes) {
  expect_rejected(replaced(kGood, "count = 108", "cout = 108"), "unknown key 'particles.cout'");
  expect_rejected(replaced(kGood, "count = 108", "count = 108\nvolume = 3"), "allowed here: count, volume_fraction");
  expect_rejected(std::string(kGood) + "[extra]\nx = 1\n", "unknown key 'extra'");
}

TEST(SceneFile, RejectsWrongTypes) {
  expect_rejected(replaced(kGood, "count = 108", "count = \"many\""), "particles.count = 'many' has the wrong type");
  expect_rejected(replaced(kGood, "count = 108", "count = 108.5"), "expected an integer");
  expect_rejected(replaced(kGood, "dt = 0.02", "dt = \"small\""), "time.dt = 'small' has the wrong type");
  expect_rejected(replaced(kGood, "kind = \"shear\"", "kind = 3"), "kind = 3 has the wrong type");
}

TEST(SceneFile, RejectsValuesOutOfRangeNamingKeyValueAndRange) {
  expect_rejected(replaced(kGood, "volume_fraction = 0.5", "volume_fraction = 0.8"),
                  "volume fraction phi = 0.8 is out of range: it must be in (0, 0.74048]");
  expect_rejected(replaced(kGood, "volume_fraction = 0.5", "volume_fraction = 0"), "volume fraction phi = 0 is");
  expect_rejected(replaced(kGood, "stiffness = 1.0", "stiffness = -2"), "contact.stiffness = -2 is out of range");
  expect_rejected(replaced(kGood, "ratio = 0.3", "ratio = -1"), "contact.ratio = -1 is out of range");
  expect_rejected(replaced(kGood, "ratio = 0.3", "restitution = 1.5"), "contact.restitution = 1.5 is out of range");
  expect_rejected(replaced(kGood, "ratio = 0.3", "dashpot = 0"), "contact.dashpot = 0 is out of range");
  expect_rejected(replaced(kGood, "dt = 0.02", "dt = 0"),
                  "time step dt = 0 is out of range: it must be a finite number > 0");
  expect_rejected(replaced(kGood, "steps = 100", "steps = 0"), "time.steps = 0 is out of range");
  expect_rejected(replaced(kGood, "steps = 100", "steps = 100\nwarmup_steps = 100"),
                  "warm-up steps = 100 is out of range: it must be below steps = 100");
  expect_rejected(replaced(kGood, "kind = \"shear\"", "kind = \"stir\""), "kind = \"stir\" is not allowed");
  expect_rejected(replaced(kGood, "count = 108", "count = 4"), "N = 4 is too small for the box");
  expect_rejected(replaced(kGood, "[particles]", "[particles]\nmass = 0"), "particles.mass = 0 is out of range");
}

TEST(SceneFile, RejectsMissingOrConflictingKeysAndInvalidToml) {
  expect_rejected(replaced(kGood, "steps = 100", ""), "missing key 'time.steps'");
  expect_rejected(replaced(kGood, "ratio = 0.3", "ratio = 0.3\nrestitution = 0.5"), "give exactly one of");
  expect_rejected(replaced(kGood, "ratio = 0.3", ""), "give exactly one of");
  expect_rejected(replaced(kGood, "name = \"t\"", ""), "missing key 'name'");
  expect_rejected(replaced(kGood, "[flow]", "[flow"), "not valid TOML");
  expect_rejected(std::string(kGood) + "[collision]\nphase = 0.5\n", "only for kind = \"collision\"");
}

TEST(SceneFile, InitialStateIsFccByDefaultOrRandomAndABadOneIsRefusedAtItsLine) {
  EXPECT_EQ(parse_scene(kGood, "good.toml").shear.initial, InitialState::fcc);
  EXPECT_EQ(parse_scene(replaced(kGood, "count = 108", "count = 108\ninitial = \"fcc\""), "good.toml").shear.initial,
            InitialState::fcc);
  EXPECT_EQ(parse_scene(replaced(kGood, "count = 108", "count = 108\ninitial = \"random\""), "good.toml").shear.initial,
            InitialState::random);
  // kGood opens with an empty line, so "count = 108" is line 5 and the key line 6; its value starts at column 11.
  expect_rejected(replaced(kGood, "count = 108", "count = 108\ninitial = \"glass\""),
                  "bad.toml:6:11: particles.initial = \"glass\" is not allowed: it must be one of fcc");
  expect_rejected(replaced(kGood, "count = 108", "count = 108\ninitial = 1"),
                  "particles.initial = 1 has the wrong type: expected a string");
}

TEST(Planner, PicksTheFastestMeasuredKernelAtTheNearestPoint) {
  const Scene scene = parse_scene(kGood, "good.toml");
  const std::vector<BenchmarkRow> rows{
      {"full_step", "oracle", 108, 0.5, 1, 8e6},          // nearest point, slower
      {"full_step", "aos", 108, 0.5, 1, 2e7},             // nearest point, fastest
      {"full_step", "aos", 108, 0.5, 2, 1.5e7},           // 2 threads slower at this size
      {"full_step", "oracle", 10976, 0.5, 1, 9e7},        // far away: ignored
      {"full_step", "no-such-kernel", 108, 0.5, 1, 1e9},  // not registered: ignored
      {"force_only", "oracle", 108, 0.5, 1, 5e8},         // not a full step: ignored
  };
  const auto registered = [](std::string_view name) {
    for (const auto& k : registered_kernels())
      if (k.name == name) return true;
    return false;
  };
  const Plan plan = make_plan(scene, rows, {});
  if (registered("aos")) {
    EXPECT_EQ(plan.kernel, "aos");
    EXPECT_EQ(plan.threads, 1);
    ASSERT_TRUE(plan.seconds_per_step.has_value());
    EXPECT_NEAR(*plan.seconds_per_step, 108 / 2e7, 1e-15);
  } else {
    EXPECT_EQ(plan.kernel, "oracle");
  }
  // An override is honoured, and its own measurement used for the timing.
  const Plan forced = make_plan(scene, rows, {std::string("oracle"), std::nullopt, 2});
  EXPECT_EQ(forced.kernel, "oracle");
  ASSERT_TRUE(forced.seconds_per_step.has_value());
  EXPECT_NEAR(*forced.seconds_per_step, 108 / 8e6, 1e-15);
  EXPECT_THROW((void)make_plan(scene, rows, {std::string("no-such-kernel"), std::nullopt, 2}), std::invalid_argument);
}

// contact.scheme names one of the six contact schemes; a bad name is refused
// at its line and column with the list; the parallel model takes only the
// plain one (refused by the scene's validation, which names both).
TEST(SceneFile, SchemeKeyChoosesTheContactSchemeByName) {
  EXPECT_EQ(parse_scene(kGood, "good.toml").shear.scheme, kPlainScheme);
  for (const NamedScheme& named : kContactSchemes) {
    const std::string text =
        replaced(kGood, "ratio = 0.3", "ratio = 0.3\nscheme = \"" + std::string(named.name) + "\"");
    const Scene scene = parse_scene(text, "s.toml");
    EXPECT_EQ(scene.shear.scheme, named.scheme) << named.name;
    EXPECT_EQ(checked_shear_scene(scene)->scheme, named.scheme) << named.name;
  }
  // Line 10, column 10: the value of `scheme = "rk4"` (kGood starts with a newline).
  expect_rejected(
      replaced(kGood, "ratio = 0.3", "ratio = 0.3\nscheme = \"rk4\""),
      "bad.toml:10:10: contact.scheme = \"rk4\" is not allowed: it must be one of " + contact_scheme_names());
  expect_rejected(replaced(kGood, "ratio = 0.3", "ratio = 0.3\nscheme = 2"), "contact.scheme = 2 has the wrong type");
  expect_rejected(replaced(kGood, "ratio = 0.3", "ratio = 0.3\nmodel = \"parallel\"\nscheme = \"exp-event\""),
                  "scheme = 'exp-event' applies to the series model only");
  const char* collision =
      "name = \"c\"\nkind = \"collision\"\n[contact]\nstiffness = 1.0\nratio = 0.3\nscheme = \"euler-step\"\n"
      "[time]\ndt = 0.02\n";
  EXPECT_EQ(parse_scene(collision, "c.toml").collision.scheme, parse_contact_scheme("euler-step"));
}

TEST(SceneFile, PrecisionIsDoubleByDefaultAndOneOfDoubleFloatAuto) {
  EXPECT_EQ(parse_scene(kGood, "good.toml").precision, "double");
  for (const char* value : {"double", "float", "auto"}) {
    const Scene scene = parse_scene(std::string(kGood) + "[run]\nprecision = \"" + value + "\"\n", "p.toml");
    EXPECT_EQ(scene.precision, value);
  }
  expect_rejected(std::string(kGood) + "[run]\nprecision = \"half\"\n",
                  "run.precision = \"half\" is not allowed: it must be one of double, float, auto");
  expect_rejected(std::string(kGood) + "[run]\nprecision = 32\n", "run.precision = 32 has the wrong type");
}

// One measured point (N = 108, phi = 0.5) where the float kernel runs at
// `float_rate` against simd's 5e7 and soa's 4e7 (1 thread).
std::vector<BenchmarkRow> rows_with_float_at(double float_rate) {
  return {{"full_step", "simd", 108, 0.5, 1, 5e7},
          {"full_step", "soa", 108, 0.5, 1, 4e7},
          {"full_step", "simd-float", 108, 0.5, 1, float_rate},
          {"full_step", "simd-float", 10976, 0.5, 1, 1e9}};  // far away: ignored
}

Scene with_precision(const char* precision, const char* scene_text = kGood) {
  return parse_scene(std::string(scene_text) + "[run]\nprecision = \"" + precision + "\"\n", "p.toml");
}

TEST(Planner, DoubleUnlessTheSceneOrAFlagAsksForFloat) {
  const auto fast_float = rows_with_float_at(6e7);  // 1.2x the fastest double
  const Plan by_default = make_plan(parse_scene(kGood, "good.toml"), fast_float, {});
  EXPECT_EQ(by_default.kernel, "simd");
  EXPECT_EQ(by_default.precision, "double");
  EXPECT_EQ(by_default.precision_request, "double");
  EXPECT_FALSE(std::count(by_default.valid_kernels.begin(), by_default.valid_kernels.end(), "simd-float"));
  EXPECT_NE(by_default.precision_reason.find("run.precision = \"double\""), std::string::npos)
      << by_default.precision_reason;

  // Float when asked, even where it is slower.
  const Plan asked = make_plan(with_precision("float"), rows_with_float_at(3e7), {});
  EXPECT_EQ(asked.kernel, "simd-float");
  EXPECT_EQ(asked.precision, "float");
  ASSERT_TRUE(asked.seconds_per_step.has_value());
  EXPECT_NEAR(*asked.seconds_per_step, 108 / 3e7, 1e-15);

  // A flag over the scene, both ways.
  EXPECT_EQ(make_plan(with_precision("float"), fast_float, {.precision = "double"}).kernel, "simd");
  EXPECT_EQ(make_plan(parse_scene(kGood, "good.toml"), fast_float, {.precision = "float"}).kernel, "simd-float");
  try {
    (void)make_plan(parse_scene(kGood, "good.toml"), fast_float, {.precision = "half"});
    ADD_FAILURE() << "precision half was planned";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(
        std::string(error.what()).find("precision = 'half' is not allowed: it must be one of double, float, auto"),
        std::string::npos)
        << error.what();
  }
}

TEST(Planner, AutoPicksFloatOnlyWhenMeasuredFasterByTheMarginAndTheSceneAllowsIt) {
  const Plan faster = make_plan(with_precision("auto"), rows_with_float_at(6e7), {});
  EXPECT_EQ(faster.kernel, "simd-float");
  EXPECT_EQ(faster.precision, "float");
  EXPECT_EQ(faster.precision_request, "auto");
  EXPECT_NE(faster.precision_reason.find("auto: float"), std::string::npos) << faster.precision_reason;

  // Faster, but within the margin: not known to be faster, so double.
  const Plan marginal = make_plan(with_precision("auto"), rows_with_float_at(5e7 * kFloatSpeedMargin * 0.99), {});
  EXPECT_EQ(marginal.kernel, "simd");
  EXPECT_EQ(marginal.precision, "double");
  EXPECT_NE(marginal.precision_reason.find("not more than"), std::string::npos) << marginal.precision_reason;
  EXPECT_FALSE(std::count(marginal.valid_kernels.begin(), marginal.valid_kernels.end(), "simd-float"));

  const Plan slower = make_plan(with_precision("auto"), rows_with_float_at(3e7), {});
  EXPECT_EQ(slower.kernel, "simd");
  EXPECT_EQ(make_plan(with_precision("auto"), {}, {}).precision, "double") << "no data: no evidence for float";

  // A binary collision never runs in float on its own choice.
  const char* collision = R"(
name = "c"
kind = "collision"
[contact]
stiffness = 1.0
restitution = 0.6
[time]
dt = 0.02
)";
  const std::vector<BenchmarkRow> collision_rows{{"full_step", "simd", 2, 0.0, 1, 5e7},
                                                 {"full_step", "simd-float", 2, 0.0, 1, 5e8}};
  const Plan binary = make_plan(with_precision("auto", collision), collision_rows, {});
  EXPECT_EQ(binary.kernel, "simd");
  EXPECT_NE(binary.precision_reason.find("binary collision"), std::string::npos) << binary.precision_reason;
  EXPECT_FALSE(float_refusal(with_precision("auto", collision)).empty());
  EXPECT_TRUE(float_refusal(with_precision("auto")).empty());
}

TEST(Planner, ARequestedKernelRunsAtItsOwnPrecisionUnlessOneIsAskedFor) {
  const auto rows = rows_with_float_at(6e7);
  // --kernel alone: that kernel, whatever the scene's precision.
  EXPECT_EQ(make_plan(with_precision("float"), rows, {.kernel = "simd"}).kernel, "simd");
  EXPECT_EQ(make_plan(with_precision("double"), rows, {.kernel = "simd-float"}).precision, "float");
  // --kernel with --precision: its twin.
  EXPECT_EQ(make_plan(parse_scene(kGood, "good.toml"), rows, {.kernel = "simd", .precision = "float"}).kernel,
            "simd-float");
  EXPECT_EQ(make_plan(parse_scene(kGood, "good.toml"), rows, {.kernel = "simd-float", .precision = "double"}).kernel,
            "simd");
  // A kernel pinned in the scene takes the scene's precision; with auto, its own.
  const std::string pinned = std::string(kGood) + "[run]\nkernel = \"simd\"\n";
  EXPECT_EQ(make_plan(parse_scene(pinned + "precision = \"float\"\n", "k.toml"), rows, {}).kernel, "simd-float");
  EXPECT_EQ(make_plan(parse_scene(pinned + "precision = \"auto\"\n", "k.toml"), rows, {}).kernel, "simd");
  // No float twin: refused by name.
  try {
    (void)make_plan(parse_scene(kGood, "good.toml"), rows, {.kernel = "oracle", .precision = "float"});
    ADD_FAILURE() << "oracle in float was planned";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("not available for kernel 'oracle'"), std::string::npos) << error.what();
  }
}

TEST(ShippedScenes, ShearBoxesLetThePlannerChooseThePrecision) {
  for (const auto& entry : std::filesystem::directory_iterator(kScenes)) {
    if (entry.path().extension() != ".toml") continue;
    const Scene scene = load_scene(entry.path());
    SCOPED_TRACE(entry.path().string());
    EXPECT_EQ(scene.precision, scene.kind == SceneKind::shear ? "auto" : "double");
  }
}

TEST(Planner, ShearOnlyWhenShearedAndRefusesAnUnstableStep) {
  const Plan sheared = make_plan(parse_scene(kGood, "a.toml"), {}, {});
  EXPECT_TRUE(sheared.lees_edwards);
  const Plan still = make_plan(parse_scene(replaced(kGood, "shear_rate = 0.01", "shear_rate = 0"), "b.toml"), {}, {});
  EXPECT_FALSE(still.lees_edwards);
  // Above 1/sqrt(2) T_n, the bound for 12 contacts (shearbench/harness/stability.hpp): the
  // plan reports the bound, the scene's one validation refuses the step.
  const Scene unstable = parse_scene(replaced(kGood, "dt = 0.02", "dt = 0.72"), "c.toml");
  const Plan unstable_plan = make_plan(unstable, {}, {});
  EXPECT_GT(unstable_plan.dt, unstable_plan.stability_limit);
  try {
    (void)checked_shear_scene(unstable);
    FAIL() << "dt = 0.72 T_n was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what())
                  .find("c.toml: time step dt = 0.72 T_n is out of range: it must be below the "
                        "stability limit"),
              std::string::npos)
        << error.what();
  }
  const Plan coarse = make_plan(parse_scene(replaced(kGood, "dt = 0.02", "dt = 0.2"), "d.toml"), {}, {});
  EXPECT_FALSE(coarse.warnings.empty());
}

}  // namespace
}  // namespace shearbench
