// The contact schemes of the speed-versus-accuracy study: the goal
// of the corrected events, the observed orders, and the contact law at the
// extremes of T_n/T_r (the harness-side stability tests are stability_test.cpp).
// Units: a = m = K = 1, so T_n = 1 and T_r = 1 / ratio.

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/collision.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/analysis/accuracy_study.hpp>
#include <shearbench/analysis/convergence.hpp>

namespace shearbench {
namespace {

const ContactScheme kPlain = parse_contact_scheme("exp-touch");
const ContactScheme kCorrected = parse_contact_scheme("exp-event");
const ContactScheme kEuler = parse_contact_scheme("euler-touch");
constexpr int kPhases = 16;

double worst_restitution_error(const ContactScheme& scheme, double ratio, double dt) {
  return measure_accuracy("oracle", "double", scheme, ratio, dt, kPhases, 7).restitution_error_worst;
}

TEST(ContactSchemes, NamesRoundTripAndUnknownNamesAreRefusedWithTheList) {
  for (const NamedScheme& s : kContactSchemes) EXPECT_EQ(to_string(parse_contact_scheme(s.name)), s.name);
  EXPECT_EQ(to_string(kPlainScheme), "exp-touch");
  try {
    (void)parse_contact_scheme("rk4");
    FAIL() << "an unknown scheme was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'rk4'"), std::string::npos) << what;
    EXPECT_NE(what.find("exp-event"), std::string::npos) << what;
  }
}

// The accuracy goal of the corrected events: relative e error <= 1e-3 at
// dt = T_n/50 over T_n/T_r in [0, 0.5], worst case over touch phases. Measured
// (16 phases, seed 7): 2.3e-8, 3.8e-6, 1.2e-5, 5.0e-5 and 1.85e-4 at the ratios
// below. Each is held to twice its measured value (at least 1e-7, the round-off
// scale of a near-elastic e), so that a scheme half as accurate fails; the goal
// itself is then met with a margin of 2.7x. The plain scheme misses the goal by
// an order of magnitude at 0.5 (the control that makes this test able to fail).
TEST(ContactSchemes, CorrectedEventsMeetTheRestitutionGoalAtOneFiftiethOfTn) {
  const std::vector<std::pair<double, double>> measured{
      {0.0, 2.3e-8}, {0.1, 3.8e-6}, {0.25, 1.2e-5}, {0.4, 5.0e-5}, {0.5, 1.85e-4}};
  for (const auto& [ratio, error] : measured) {
    const double worst = worst_restitution_error(kCorrected, ratio, 0.02);
    EXPECT_LE(worst, std::max(2.0 * error, 1e-7)) << "ratio " << ratio;
    EXPECT_LE(worst, 1e-3) << "ratio " << ratio;
  }
  EXPECT_GT(worst_restitution_error(kPlain, 0.5, 0.02), 1e-2);
}

// The same goal on every registered kernel, each in its own precision: every
// kernel implements the corrected events (the pair physics is written once,
// physics/pair_update.hpp), and meets the 1e-3 goal at T_n/50 with them. At
// T_n/T_r = 0.5, the worst ratio of the goal's range (the oracle's 1.85e-4
// above), a double kernel's error equals the oracle's to round-off of the
// trajectory (contacts agree with it to 1e-12; held to 1e-9 of e here), and
// float's stays within 2e-4 of it (twice its round-off floor of about 1e-4:
// results/accuracy.md has 2.27e-4 for float against 1.84e-4 for double).
TEST(ContactSchemes, EveryKernelImplementsTheCorrectedEventsAndMeetsTheGoal) {
  for (const double ratio : {0.25, 0.5}) {
    const double oracle = worst_restitution_error(kCorrected, ratio, 0.02);
    for (const KernelInfo& info : registered_kernels()) {
      SCOPED_TRACE(std::string(info.name) + ", ratio " + std::to_string(ratio));
      for (const NamedScheme& named : kContactSchemes) {
        EXPECT_TRUE(implements(info, named.scheme)) << named.name;
      }
      if (!implements(info, kCorrected)) continue;
      const std::string precision(info.precision);
      const double worst = measure_accuracy(std::string(info.name), precision, kCorrected, ratio, 0.02, kPhases, 7)
                               .restitution_error_worst;
      EXPECT_LE(worst, 1e-3);
      EXPECT_NEAR(worst, oracle, precision == "double" ? 1e-9 : 2e-4);
    }
  }
}

// A kernel that takes the plain events only is refused any other by name, with
// the schemes it does take (no registered kernel is such a kernel now).
TEST(ContactSchemes, AKernelIsRefusedASchemeItDoesNotImplementWithTheOnesItTakes) {
  KernelInfo touch_only = find_kernel("oracle");
  touch_only.contact_events = 1u << static_cast<unsigned>(ContactEvents::touch);
  EXPECT_NO_THROW(require_implemented(touch_only, kPlain));
  EXPECT_NO_THROW(require_implemented(touch_only, kEuler));
  try {
    require_implemented(touch_only, kCorrected);
    FAIL() << "exp-event was accepted by a kernel with the touch events only";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("scheme = 'exp-event' is not implemented by kernel 'oracle': it takes exp-touch, euler-touch"),
              std::string::npos)
        << what;
  }
}

TEST(ContactSchemes, CorrectedEventsAreSecondOrderInRestitutionThePlainSchemeFirst) {
  const std::vector<double> steps{0.04, 0.02, 0.01, 0.005};
  for (const double ratio : {0.2, 0.45}) {
    std::vector<double> corrected, plain;
    for (const double dt : steps) {
      corrected.push_back(worst_restitution_error(kCorrected, ratio, dt));
      plain.push_back(worst_restitution_error(kPlain, ratio, dt));
    }
    EXPECT_NEAR(observed_order(steps, corrected), 2.0, 0.3) << "ratio " << ratio;
    EXPECT_NEAR(observed_order(steps, plain), 1.0, 0.2) << "ratio " << ratio;
  }
}

// Euler's decay factor 1 - dt/T_r leaves the unit interval for dt > 2 T_r.
TEST(ContactSchemes, ExplicitEulerIsRefusedBeyondTwiceTheRelaxationTimeWithTheBound) {
  KernelSetup setup;
  setup.law = {1.0, 0.005, 2.0};  // T_r = 0.005
  setup.dt = 0.02;
  setup.box = {12.0, 0.0};
  setup.scheme = kEuler;
  try {
    (void)make_kernel("oracle", setup);
    FAIL() << "explicit Euler at dt = 4 T_r was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("dt <= 2 T_r = 0.01"), std::string::npos) << what;
    EXPECT_NE(what.find("dt = 0.02"), std::string::npos) << what;
  }
  setup.dt = 0.0099;  // just inside the bound
  EXPECT_NO_THROW((void)make_kernel("oracle", setup));
  // The exponential update has no such bound.
  setup.dt = 0.02;
  setup.scheme = kPlain;
  EXPECT_NO_THROW((void)make_kernel("oracle", setup));

  // With the check off, Euler's force on a steadily loaded contact grows
  // without bound at dt = 4 T_r, while the exponential one settles.
  const ContactLaw law{1.0, 0.005, 2.0};
  const ContactUpdate<ContactModel::series> euler(law, 0.02, ForceUpdate::euler);
  const ContactUpdate<ContactModel::series> exact(law, 0.02, ForceUpdate::exponential);
  double f_euler = 0.0, f_exact = 0.0;
  for (int k = 0; k < 100; ++k) {
    f_euler = euler.advance(f_euler, 1e-4, 0.01, false);
    f_exact = exact.advance(f_exact, 1e-4, 0.01, false);
  }
  EXPECT_GT(std::fabs(f_euler), 1e20);
  EXPECT_NEAR(f_exact, law.stiffness * law.relaxation_time() * 1e-4 / 0.02, 1e-15);  // R v_n
}

// T_r -> 0 (T_n/T_r = 1e6, dt = 2e4 T_r): R = K T_r vanishes, so the contact
// is a weak dashpot (overdamped far beyond critical): the pair never rebounds,
// as the analytic solution says, and the exponential update stays bounded at
// the viscous force R v_n instead of oscillating (explicit Euler is refused).
TEST(ContactSchemes, AVanishingRelaxationTimeSticksAndStaysBounded) {
  constexpr double kRatio = 1e6;
  ASSERT_TRUE(reference::series_collision(kRatio).sticks());
  for (const ContactScheme& scheme : {kPlain, kCorrected}) {
    SCOPED_TRACE(std::string(to_string(scheme)));
    CollisionSetup setup;
    setup.ratio = kRatio;
    setup.dt = 0.02;
    setup.max_time = 40.0;
    setup.scheme = scheme;
    const CollisionMeasurement run = simulate_collision(setup);
    EXPECT_FALSE(run.contact_time.has_value());
    EXPECT_EQ(run.restitution, 0.0);

    KernelSetup kernel_setup;
    kernel_setup.law = ContactLaw::from_ratio(1.0, kRatio, 1.0, 2.0);
    kernel_setup.dt = 0.02;
    kernel_setup.box = {40.0, 0.0};
    kernel_setup.scheme = scheme;
    auto kernel = make_kernel("oracle", kernel_setup);
    constexpr double kSpeed = 0.01;  // of each particle
    SystemState state;
    state.position = {Vec3(18.999, 20, 20), Vec3(21.001, 20, 20)};
    state.velocity = {Vec3(kSpeed, 0, 0), Vec3(-kSpeed, 0, 0)};
    kernel->load(state);
    const double viscous = kernel_setup.law.dashpot * 2.0 * kSpeed;  // R v_n
    for (int step = 0; step < 2000; ++step) {
      kernel->step(false);
      kernel->save(state);
      for (const ContactRecord& c : state.contacts) {
        ASSERT_LE(std::fabs(c.force), 1.01 * viscous) << "step " << step;
        ASSERT_GE(c.force, 0.0) << "step " << step;
      }
      ASSERT_TRUE(state.position[0].allFinite() && state.position[1].allFinite()) << "step " << step;
    }
    // Still in contact and still closing, barely slowed.
    ASSERT_EQ(state.contacts.size(), 1u);
    EXPECT_NEAR(state.contacts[0].force / viscous, 1.0, 1e-3);
    EXPECT_GT(state.velocity[0].x() - state.velocity[1].x(), 0.999 * 2.0 * kSpeed);
  }
}

// T_r -> infinity (T_n/T_r = 1e-9): e -> 1, and a gas of 64 particles keeps its
// energy (kinetic + spring f^2 / 2K) to the integrator's second order over
// hundreds of collisions: halving dt divides the largest excursion by about 4.
double largest_energy_excursion(const ContactScheme& scheme, double dt, double duration) {
  ShearScene scene;
  scene.particles = 64;
  scene.volume_fraction = 0.3;
  scene.law = ContactLaw::from_ratio(1.0, 1e-9, scene.mass, 2.0);
  scene.shear_rate = 0.0;
  scene.dt = dt;
  scene.scheme = scheme;
  scene.packing_sweeps = 50;
  scene.sample_every = 1;
  scene.seed = 5;
  SystemState state = initial_shear_state(validate(scene));
  std::mt19937_64 rng(3);
  std::normal_distribution<double> speed(0.0, 0.05);
  for (Vec3& v : state.velocity) v = Vec3(speed(rng), speed(rng), speed(rng));
  auto kernel = make_kernel("oracle", scene.kernel_setup());
  kernel->load(state);
  const auto steps = static_cast<int>(std::lround(duration / dt));
  double first = 0.0, excursion = 0.0;
  std::uint64_t collisions = 0;
  std::size_t previous_contacts = 0;
  for (int step = 0; step < steps; ++step) {
    const StepSample sample = kernel->step(true);
    SystemState now;
    kernel->save(now);
    double energy = 0.5 * sample.kinetic.trace();
    for (const ContactRecord& c : now.contacts) energy += 0.5 * c.force * c.force / scene.law.stiffness;
    if (step == 0) first = energy;
    excursion = std::max(excursion, std::fabs(energy / first - 1.0));
    if (now.contacts.size() > previous_contacts) collisions += now.contacts.size() - previous_contacts;
    previous_contacts = now.contacts.size();
  }
  EXPECT_GT(collisions, 200u) << "the gas should collide many times";
  return excursion;
}

TEST(ContactSchemes, AnInfiniteRelaxationTimeIsElasticAndConservesEnergyToSecondOrder) {
  for (const ContactScheme& scheme : {kPlain, kCorrected}) {
    SCOPED_TRACE(std::string(to_string(scheme)));
    CollisionSetup setup;
    setup.ratio = 1e-9;
    setup.dt = 0.02;
    setup.scheme = scheme;
    EXPECT_NEAR(simulate_collision(setup).restitution, 1.0, 1e-4);
    EXPECT_LT(largest_energy_excursion(scheme, 0.02, 200.0), 1e-3);
    // The largest excursion comes from the worst-phased contact event, so it
    // is compared where both steps are in the asymptotic range.
    const double coarse = largest_energy_excursion(scheme, 0.01, 200.0);
    const double fine = largest_energy_excursion(scheme, 0.005, 200.0);
    EXPECT_NEAR(std::log2(coarse / fine), 2.0, 0.4) << coarse << " " << fine;
  }
}

// Either side of the critical ratio: e falls continuously to zero below it,
// as the analytic ~0.77 sqrt(1 - ratio / critical), and the pair sticks above.
// At dt = T_n/400 the corrected events are measured at relative errors of 2.2e-6,
// 1.4e-5 and 1.9e-4 at 5 %, 1 % and 0.2 % below the critical ratio (the error
// grows as u touches zero more tangentially); the tolerance 1e-3 is five times
// the largest. The plain scheme's 7.5e-4, -2.0e-3 and -1.6e-2 fail it at the two
// nearest points (the control).
TEST(ContactSchemes, RestitutionVanishesContinuouslyAtTheCriticalRatioAndThePairSticksBeyond) {
  const double critical = reference::series_critical_ratio();
  double previous = 1.0;
  for (const double below : {0.05, 0.01, 0.002}) {
    const double ratio = critical * (1.0 - below);
    CollisionSetup setup;
    setup.ratio = ratio;
    setup.dt = 0.0025;
    setup.scheme = kCorrected;
    const CollisionMeasurement run = simulate_collision(setup);
    const double exact = reference::series_collision(ratio).restitution;
    ASSERT_TRUE(run.contact_time.has_value()) << "ratio " << ratio;
    EXPECT_NEAR(run.restitution / exact, 1.0, 1e-3) << "ratio " << ratio;
    EXPECT_LT(run.restitution, previous);
    previous = run.restitution;
    if (below <= 0.01) {
      setup.scheme = kPlain;
      EXPECT_GT(std::fabs(simulate_collision(setup).restitution / exact - 1.0), 1e-3) << "control, ratio " << ratio;
    }
  }
  EXPECT_LT(previous, 0.05);
  for (const double above : {1.002, 1.01, 1.1}) {
    CollisionSetup setup;
    setup.ratio = critical * above;
    setup.dt = 0.0025;
    setup.scheme = kCorrected;
    const CollisionMeasurement run = simulate_collision(setup);
    EXPECT_FALSE(run.contact_time.has_value()) << "ratio " << setup.ratio;
    EXPECT_EQ(run.restitution, 0.0);
  }
}

}  // namespace
}  // namespace shearbench
