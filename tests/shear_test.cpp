// The shear-box harness with the oracle kernel: momentum, the mean velocity
// profile across the Lees-Edwards boundary, list rebuilds, stress signs and
// reproducibility.

#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/analysis/shear_accuracy.hpp>
#include <shearbench/formats/lammps_export.hpp>
#include <shearbench/runs/rheology_study.hpp>

namespace shearbench {
namespace {

ShearScene small_scene(double phi, double shear_rate) {
  ShearScene scene;
  scene.particles = 256;
  scene.volume_fraction = phi;
  scene.shear_rate = shear_rate;
  scene.law = {1.0, 1.0 / 0.3, 2.0};
  scene.dt = 0.02;
  scene.packing_sweeps = 100;
  scene.seed = 3;
  return scene;
}

TEST(ShearBox, MomentumIsConservedToRoundOffAcrossContactsAndBoundaryCrossings) {
  // Strong shear so that many particles cross the sheared boundary and collide.
  const ShearScene scene = small_scene(0.5, 0.05);
  const KernelSetup setup = scene.kernel_setup();
  auto kernel = make_kernel("oracle", setup);
  SystemState state = initial_shear_state(validate(scene));
  // Random velocity fluctuations so that particles cross the boundary early.
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> fluctuation(-0.3, 0.3);
  for (Vec3& v : state.velocity) v += Vec3(fluctuation(rng), fluctuation(rng), fluctuation(rng));
  kernel->load(state);
  auto total = [](const SystemState& s) {
    Vec3 p = Vec3::Zero();
    for (const Vec3& v : s.velocity) p += v;  // m = 1
    return p;
  };
  // A crossing of the z boundary changes v_x by the image velocity on purpose;
  // add it back to get the momentum the contact forces alone act on.
  Vec3 expected = total(state);
  double crossing_momentum = 0.0;
  std::size_t crossings = 0, contact_steps = 0;
  const double side = setup.box.side;
  std::vector<Vec3> previous = state.position;
  for (int step = 0; step < 1500; ++step) {
    kernel->step(false);
    kernel->save(state);
    for (std::size_t i = 0; i < state.size(); ++i) {
      const double dz = state.position[i].z() - previous[i].z();
      if (std::fabs(dz) > side / 2) {
        crossing_momentum += (dz < 0 ? 1.0 : -1.0) * setup.box.image_velocity();
        ++crossings;
      }
    }
    previous = state.position;
    contact_steps += state.contacts.empty() ? 0 : 1;
    Vec3 p = total(state);
    p.x() += crossing_momentum;
    ASSERT_LT((p - expected).norm(), 1e-12 * static_cast<double>(state.size())) << "step " << step;
  }
  EXPECT_GT(crossings, 10u);
  EXPECT_GT(contact_steps, 100u);
}

TEST(ShearBox, MeanVelocityProfileStaysLinearAcrossTheLeesEdwardsBoundary) {
  // Fast shear, so that particles often cross the sheared boundary.
  ShearScene scene = small_scene(0.4, 0.1);
  scene.particles = 500;
  scene.steps = 6000;
  scene.warmup_steps = 1000;
  scene.profile_bins = 8;
  const ShearResult result = run_shear(validate(scene));
  const double side = result.side;
  const double image_velocity = scene.shear_rate * side;
  ASSERT_EQ(result.velocity_profile.size(), 8u);
  // Every bin, the two next to the boundary included, follows gamma z. A
  // velocity not shifted on crossing would put the edge bins off by a sizeable
  // fraction of gamma L.
  for (std::size_t b = 0; b < 8; ++b) {
    const double z = (static_cast<double>(b) + 0.5) / 8.0 * side;
    EXPECT_NEAR(result.velocity_profile[b], scene.shear_rate * z, 0.04 * image_velocity) << "bin " << b;
  }
  // And the slope over the box equals the imposed shear rate.
  double sz = 0, sv = 0, szz = 0, szv = 0;
  for (std::size_t b = 0; b < 8; ++b) {
    const double z = (static_cast<double>(b) + 0.5) / 8.0 * side, v = result.velocity_profile[b];
    sz += z, sv += v, szz += z * z, szv += z * v;
  }
  const double slope = (8 * szv - sz * sv) / (8 * szz - sz * sz);
  EXPECT_NEAR(slope, scene.shear_rate, 0.05 * scene.shear_rate);
  EXPECT_GT(result.mean_contacts_per_particle, 0.0);
}

TEST(ShearBox, NeighbourListWithSkinGivesTheSameTrajectoryAsRebuildingEveryStep) {
  ShearScene scene = small_scene(0.55, 0.02);
  scene.steps = 1000;
  scene.sample_every = 1;
  ShearScene every_step = scene;
  every_step.skin = 0.0;
  const ShearResult with_skin = run_shear(validate(scene));
  const ShearResult rebuilt = run_shear(validate(every_step));
  EXPECT_EQ(rebuilt.counters.rebuilds, scene.steps + 1);
  EXPECT_LT(with_skin.counters.rebuilds, scene.steps / 10);
  EXPECT_GT(with_skin.counters.rebuilds, 1u);
  ASSERT_EQ(with_skin.samples.size(), rebuilt.samples.size());
  for (std::size_t k = 0; k < with_skin.samples.size(); ++k) {
    ASSERT_EQ(with_skin.samples[k].collisional, rebuilt.samples[k].collisional) << "sample " << k;
    ASSERT_EQ(with_skin.samples[k].streaming, rebuilt.samples[k].streaming) << "sample " << k;
  }
  EXPECT_GT(with_skin.mean_contacts_per_particle, 0.1);
}

TEST(ShearBox, DenseShearGivesAPressureAndAPositiveShearStress) {
  ShearScene scene = small_scene(0.55, 0.02);
  scene.steps = 4000;
  scene.warmup_steps = 1000;
  const ShearResult result = run_shear(validate(scene));
  const Mat3 total = result.mean_total();
  EXPECT_GT(total(0, 2), 0.0);  // tension-positive sigma_xz > 0 for w = gamma z e_x
  // The mean normal stress is a pressure; single normal components need not be
  // compressive (the series contact pulls while separating), but the streaming
  // part -m w'w'/V is negative definite.
  EXPECT_LT(total.trace(), 0.0);
  for (int k = 0; k < 3; ++k) EXPECT_LT(result.mean_streaming(k, k), 0.0) << k;
  EXPECT_TRUE(total.isApprox(total.transpose(), 1e-12));
}

TEST(ShearBox, SameSceneAndSeedGiveBitwiseTheSameResult) {
  ShearScene scene = small_scene(0.5, 0.02);
  scene.steps = 500;
  const ShearResult a = run_shear(validate(scene));
  const ShearResult b = run_shear(validate(scene));
  EXPECT_EQ(a.mean_collisional, b.mean_collisional);
  EXPECT_EQ(a.mean_streaming, b.mean_streaming);
  scene.seed = 4;
  const ShearResult c = run_shear(validate(scene));
  EXPECT_NE(a.mean_streaming, c.mean_streaming);
}

// Values are checked once, at the boundary: the harness's entry points take a
// CheckedShearScene, which only validate() makes, so none of them can be handed
// an unchecked scene and none needs to check one again. A compile-time proof:
// with a plain ShearScene these calls do not compile.
template <class Scene>
constexpr bool packs = requires(const Scene& s) {
  initial_shear_state(s);
};
template <class Scene>
constexpr bool runs = requires(const Scene& s) {
  run_shear(s);
};
template <class Scene>
constexpr bool resumes = requires(const Scene& s) {
  ShearRun::resume(s, std::filesystem::path());
};
template <class Scene>
constexpr bool exports = requires(const Scene& s) {
  export_lammps(s, std::filesystem::path());
};
static_assert(!std::is_default_constructible_v<CheckedShearScene>);
static_assert(!std::is_constructible_v<CheckedShearScene, ShearScene>);
static_assert(!std::is_convertible_v<ShearScene, CheckedShearScene>);
static_assert(!packs<ShearScene> && packs<CheckedShearScene>);
static_assert(!runs<ShearScene> && runs<CheckedShearScene>);
static_assert(!resumes<ShearScene> && resumes<CheckedShearScene>);
static_assert(!exports<ShearScene> && exports<CheckedShearScene>);
static_assert(!std::is_constructible_v<ShearRun, const ShearScene&, const SystemState&>);
static_assert(std::is_constructible_v<ShearRun, const CheckedShearScene&, const SystemState&>);
// A study's points carry their checked scene (validated once, when the study is read).
static_assert(std::is_same_v<decltype(RheologyPoint::scene), CheckedShearScene>);

TEST(CheckedScene, IsTheValidatedSceneUnchangedAndSerialKeepsItValid) {
  ShearScene scene = small_scene(0.5, 0.02);
  scene.kernel = "soa";
  scene.threads = 2;
  const CheckedShearScene checked = validate(scene);
  EXPECT_EQ(checked->particles, scene.particles);
  EXPECT_EQ(checked->volume_fraction, scene.volume_fraction);
  EXPECT_EQ(checked->dt, scene.dt);
  EXPECT_EQ(checked->law.dashpot, scene.law.dashpot);
  EXPECT_EQ(checked->seed, scene.seed);
  EXPECT_EQ(checked->threads, 2);
  const CheckedShearScene one = checked.serial();
  EXPECT_EQ(one->threads, 1);
  EXPECT_EQ(one->kernel, "soa");
  EXPECT_NO_THROW((void)validate(one.get()));
}

TEST(ShearBox, RejectsABoxTooSmallForTheMinimumImage) {
  ShearScene scene = small_scene(0.5, 0.02);
  scene.particles = 4;
  try {
    validate(scene);
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("N = 4"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace shearbench

namespace shearbench {
namespace {

TEST(ShearCheckpoint, AnInterruptedAndResumedRunEqualsTheStraightRunBitForBit) {
  ShearScene scene = small_scene(0.5, 0.05);
  scene.steps = 1200;
  scene.warmup_steps = 200;
  const SystemState initial = initial_shear_state(validate(scene));
  const ShearResult straight = run_shear(validate(scene), initial);

  const auto path = std::filesystem::temp_directory_path() / "shearbench-checkpoint-test.bin";
  {
    ShearRun first(validate(scene), initial);
    first.advance(517);  // mid-run, between samples, with contacts in progress
    first.write_checkpoint(path);
  }
  ShearRun resumed = ShearRun::resume(validate(scene), path);
  EXPECT_EQ(resumed.step(), 517u);
  resumed.advance(scene.steps);
  const ShearResult result = resumed.result();
  std::filesystem::remove(path);

  EXPECT_EQ(result.mean_collisional, straight.mean_collisional);
  EXPECT_EQ(result.mean_streaming, straight.mean_streaming);
  EXPECT_EQ(result.velocity_profile, straight.velocity_profile);
  ASSERT_EQ(result.samples.size(), straight.samples.size());
  EXPECT_EQ(result.samples.back().collisional, straight.samples.back().collisional);
  EXPECT_GT(result.mean_contacts_per_particle, 0.0);
}

TEST(ShearCheckpoint, RefusesAnotherSceneAndACorruptFile) {
  ShearScene scene = small_scene(0.5, 0.05);
  scene.steps = 100;
  const auto path = std::filesystem::temp_directory_path() / "shearbench-checkpoint-refuse.bin";
  ShearRun run(validate(scene), initial_shear_state(validate(scene)));
  run.advance(50);
  run.write_checkpoint(path);
  ShearScene other = scene;
  other.shear_rate = 0.06;
  EXPECT_THROW((void)ShearRun::resume(validate(other), path), std::invalid_argument);
  // More steps and another kernel are allowed: the run is extended.
  ShearScene longer = scene;
  longer.steps = 200;
  EXPECT_NO_THROW((void)ShearRun::resume(validate(longer), path));
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  try {
    (void)ShearRun::resume(validate(scene), path);
    FAIL() << "a truncated checkpoint was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("truncated"), std::string::npos) << error.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace shearbench
