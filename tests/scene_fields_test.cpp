// One table of a shear scene's fields (shearbench/harness/scene_fields.hpp)
// writes the summary's parameters, the checkpoint's fingerprint and a scene
// file: it covers every member of ShearScene, the fingerprint keeps the text of
// the checkpoints already written, and a written scene file reads back as the
// scene, field for field.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include <shearbench/harness/scene_fields.hpp>
#include <shearbench/formats/json_output.hpp>
#include <shearbench/formats/scene_file.hpp>

namespace shearbench {
namespace {

// The number of members of an aggregate: the most initialisers of a type that
// converts to anything that it can be brace-initialised from.
struct AnyMember {
  template <class T>
  operator T() const;  // NOLINT(google-explicit-constructor): declared only, for the count
};

template <class T, class... Initialisers>
constexpr std::size_t member_count() {
  if constexpr (requires { T{Initialisers{}..., AnyMember{}}; }) {
    return member_count<T, Initialisers..., AnyMember>();
  } else {
    return sizeof...(Initialisers);
  }
}

TEST(SceneFields, CoverEveryMemberOfShearScene) {
  std::set<std::string_view> members;
  for (const SceneField& field : scene_fields()) members.insert(field.member);
  // A member added to ShearScene without a row in scene_fields.cpp fails here.
  EXPECT_EQ(members.size(), member_count<ShearScene>());
}

TEST(SceneFields, EveryKeyIsUniqueInEachPlace) {
  std::set<std::string_view> summary, fingerprint;
  std::set<std::string> file;
  for (const SceneField& field : scene_fields()) {
    EXPECT_TRUE(summary.insert(field.summary_key).second) << field.summary_key;
    if (!field.fingerprint_key.empty()) {
      EXPECT_TRUE(fingerprint.insert(field.fingerprint_key).second) << field.fingerprint_key;
    }
    if (!field.file_table.empty()) {
      EXPECT_TRUE(file.insert(std::string(field.file_table) + "." + std::string(field.file_key)).second);
    }
  }
}

// The text that checkpoints written before the table carry (format version 2):
// a change here would refuse every one of them as "another scene".
TEST(SceneFields, TheFingerprintKeepsTheTextOfEarlierCheckpoints) {
  ShearScene scene;
  scene.particles = 256;
  scene.seed = 3;
  EXPECT_EQ(scene_fingerprint(scene),
            "N=256 phi=0.5 a=1 m=1 model=series K=1 R=3.3333333333333335 r0=2 gamma=0.01 dt=0.02 warmup=0 "
            "sample_every=10 bins=10 seed=3 sweeps=1000 skin=0.3 scheme=exp-touch");
  scene.initial = InitialState::random;
  EXPECT_EQ(scene_fingerprint(scene).substr(scene_fingerprint(scene).size() - 15), " initial=random");
  // Steps, kernel, threads and the stability check are not part of it.
  ShearScene moved = scene;
  moved.steps *= 2;
  moved.kernel = "simd";
  moved.threads = 2;
  moved.stability_check = false;
  EXPECT_EQ(scene_fingerprint(moved), scene_fingerprint(scene));
}

// A scene whose every field differs from the default.
ShearScene unusual_scene() {
  ShearScene s;
  s.particles = 500;
  s.volume_fraction = 0.45;
  s.radius = 0.5;
  s.mass = 2.0;
  s.model = ContactModel::parallel;
  s.law = {3.0, 0.123456789, 1.1};
  s.scheme = kContactSchemes[3].scheme;
  s.shear_rate = -0.0123;
  s.dt = 0.015;
  s.steps = 4321;
  s.warmup_steps = 100;
  s.sample_every = 7;
  s.profile_bins = 12;
  s.seed = 99;
  s.packing_sweeps = 33;
  s.initial = InitialState::random;
  s.kernel = "soa";
  s.threads = 2;
  s.skin = 0.2;
  return s;
}

TEST(SceneFields, AWrittenSceneFileReadsBackAsTheScene) {
  const ShearScene scene = unusual_scene();
  ASSERT_NE(scene.scheme, kPlainScheme);
  const std::string text = shear_scene_file(scene, "unusual");
  const Scene read = parse_scene(text, "written.toml");
  EXPECT_EQ(read.name, "unusual");
  // Every field the file holds, by the table itself (the stability check is
  // the one it does not: no scene-file key takes it).
  for (const SceneField& field : scene_fields()) {
    if (field.file_table.empty()) continue;
    EXPECT_EQ(field.value(read.shear), field.value(scene)) << field.summary_key << "\n" << text;
  }
  EXPECT_EQ(scene_fingerprint(read.shear), scene_fingerprint(scene)) << text;
  EXPECT_EQ(read.kernel, scene.kernel);
  EXPECT_EQ(read.threads, scene.threads);
}

TEST(SceneFields, ADumpIntervalIsWrittenAsTheFileKeyItIs) {
  const ShearScene scene = unusual_scene();
  const Scene read = parse_scene(shear_scene_file(scene, "dumped", 100), "dumped.toml");
  EXPECT_EQ(read.dump_every, 100u);
  EXPECT_EQ(parse_scene(shear_scene_file(scene, "plain"), "plain.toml").dump_every, 0u);
}

TEST(SceneFields, AnUndampedContactIsWrittenAsRatioZero) {
  ShearScene scene;
  scene.law = ContactLaw::from_ratio(1.0, 0.0, 1.0, 2.0);
  ASSERT_TRUE(std::isinf(scene.law.dashpot));
  const std::string text = shear_scene_file(scene, "elastic");
  EXPECT_NE(text.find("ratio = 0.0"), std::string::npos) << text;
  EXPECT_TRUE(std::isinf(parse_scene(text, "elastic.toml").shear.law.dashpot)) << text;
}

TEST(SceneFields, ACountTomlCannotHoldIsRefusedByName) {
  ShearScene scene;
  scene.seed = std::uint64_t{1} << 63;
  try {
    (void)shear_scene_file(scene, "big");
    FAIL() << "accepted seed 2^63";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("run.seed = 9223372036854775808"), std::string::npos) << error.what();
  }
}

TEST(SceneFields, TheSummaryParametersHoldEveryField) {
  const ShearScene scene = unusual_scene();
  const nlohmann::json parameters = scene_parameters_json(scene);
  EXPECT_EQ(parameters.size(), scene_fields().size());
  EXPECT_EQ(parameters["n"], 500);
  EXPECT_EQ(parameters["dashpot"], 0.123456789);
  EXPECT_EQ(parameters["initial"], "random");
  EXPECT_EQ(parameters["stability_check"], true);
  EXPECT_EQ(parameters["kernel"], "soa");
}

}  // namespace
}  // namespace shearbench
