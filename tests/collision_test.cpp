// The simulated binary collision against the analytic solution, and the force
// history of a contact across neighbour-list rebuilds and reloads.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/collision.hpp>
#include <shearbench/analysis/convergence.hpp>

namespace shearbench {
namespace {

const std::vector<double> kSteps{0.08, 0.04, 0.02, 0.01, 0.005, 0.0025, 0.00125};

struct Errors {
  std::vector<double> contact_time;  // relative
  std::vector<double> restitution;   // absolute
};

Errors errors_against_analytic(ContactModel model, double ratio) {
  const auto exact =
      model == ContactModel::series ? reference::series_collision(ratio) : reference::parallel_collision(ratio);
  Errors errors;
  for (const double dt : kSteps) {
    const CollisionMeasurement run = simulate_collision({model, ratio, dt});
    EXPECT_TRUE(run.contact_time.has_value()) << "ratio " << ratio << " dt " << dt;
    errors.contact_time.push_back(run.contact_time.value_or(1e300) / *exact.contact_time - 1.0);
    errors.restitution.push_back(run.restitution - exact.restitution);
  }
  return errors;
}

// Observed with the plain scheme (contact history started at first touch, no
// correction for the part of the step after release): T_c converges at second
// order; e at first order, with a scatter that depends on where in a step the
// contact ends, because the force is cut off between two kicks.
class SeriesConvergence : public ::testing::TestWithParam<double> {};

TEST_P(SeriesConvergence, ContactTimeIsSecondOrderAndRestitutionFirstOrder) {
  const double ratio = GetParam();
  const Errors errors = errors_against_analytic(ContactModel::series, ratio);
  const double time_order = observed_order(kSteps, errors.contact_time);
  EXPECT_GT(time_order, 1.8) << "ratio " << ratio;
  EXPECT_LT(time_order, 2.3) << "ratio " << ratio;
  for (std::size_t k = 0; k < kSteps.size(); ++k) {
    EXPECT_LT(std::fabs(errors.contact_time[k]), 0.3 * kSteps[k] * kSteps[k]) << "dt " << kSteps[k];
    EXPECT_LT(std::fabs(errors.restitution[k]), 0.5 * kSteps[k]) << "dt " << kSteps[k];
  }
  if (ratio > 0.0) {
    EXPECT_GT(observed_order(kSteps, errors.restitution), 0.8) << "ratio " << ratio;
  } else {
    // A pure spring: e = 1 to second order.
    EXPECT_LT(std::fabs(errors.restitution.back()), 1e-5);
  }
}

INSTANTIATE_TEST_SUITE_P(Ratios, SeriesConvergence, ::testing::Values(0.0, 0.1, 0.2, 0.3, 0.4, 0.5));

TEST(ParallelConvergence, ContactTimeAndRestitutionConvergeAtFirstOrder) {
  for (const double ratio : {1.0, 2.0, 4.0}) {
    const Errors errors = errors_against_analytic(ContactModel::parallel, ratio);
    EXPECT_GT(observed_order(kSteps, errors.contact_time), 0.9) << "ratio " << ratio;
    EXPECT_GT(observed_order(kSteps, errors.restitution), 0.8) << "ratio " << ratio;
    EXPECT_LT(std::fabs(errors.restitution.back()), 2e-3) << "ratio " << ratio;
  }
}

TEST(Collision, SticksWhereTheAnalyticSolutionSticks) {
  for (const double ratio : {0.56, 0.6, 1.0, 2.0 * std::sqrt(2.0), 10.0, 1e6}) {
    const CollisionMeasurement run = simulate_collision({ContactModel::series, ratio, 0.01});
    EXPECT_FALSE(run.contact_time.has_value()) << ratio;
    EXPECT_EQ(run.restitution, 0.0) << ratio;
  }
  const CollisionMeasurement parallel = simulate_collision({ContactModel::parallel, 0.5, 0.01});
  EXPECT_FALSE(parallel.contact_time.has_value());
}

TEST(Collision, OutcomeDoesNotDependOnTheContactPhaseBeyondTheStepError) {
  const double dt = 0.005;
  const auto exact = reference::series_collision(0.3);
  for (const double phase : {0.0, 0.25, 0.5, 0.75, 0.99}) {
    const CollisionMeasurement run = simulate_collision({ContactModel::series, 0.3, dt, phase});
    ASSERT_TRUE(run.contact_time.has_value());
    EXPECT_NEAR(*run.contact_time, *exact.contact_time, 0.3 * dt * dt * *exact.contact_time) << phase;
    EXPECT_NEAR(run.restitution, exact.restitution, 0.5 * dt) << phase;
  }
}

// Two particles in contact, stepped in one kernel; returns the saved state
// after each step.
std::vector<SystemState> collide_for(const KernelSetup& setup, int steps, int reload_at = -1) {
  auto kernel = make_kernel("oracle", setup);
  SystemState state;
  state.position = {Vec3(19.0, 20.0, 20.0), Vec3(21.0, 20.0, 20.0)};
  state.velocity = {Vec3(0.01, 0.0, 0.0), Vec3(-0.01, 0.0, 0.0)};
  kernel->load(state);
  std::vector<SystemState> trajectory;
  for (int k = 0; k < steps; ++k) {
    if (k == reload_at) {
      kernel->save(state);
      kernel = make_kernel("oracle", setup);
      kernel->load(state);
    }
    kernel->step(false);
    kernel->save(state);
    trajectory.push_back(state);
  }
  return trajectory;
}

KernelSetup collision_kernel_setup(double skin) {
  KernelSetup setup;
  setup.law = {1.0, 1.0 / 0.3, 2.0};
  setup.dt = 0.02;
  setup.box = {40.0, 0.0};
  setup.skin = skin;
  return setup;
}

TEST(ContactHistory, SurvivesNeighbourListRebuildsInTheMiddleOfAContact) {
  // Skin 0 rebuilds the list at every step, inside the contact too; the
  // default skin never rebuilds during this collision. Same trajectory, bit for bit.
  const auto every_step = collide_for(collision_kernel_setup(0.0), 200);
  const auto rarely = collide_for(collision_kernel_setup(0.3), 200);
  int steps_in_contact = 0;
  for (std::size_t k = 0; k < every_step.size(); ++k) {
    ASSERT_EQ(every_step[k].position, rarely[k].position) << "step " << k;
    ASSERT_EQ(every_step[k].velocity, rarely[k].velocity) << "step " << k;
    ASSERT_EQ(every_step[k].contacts, rarely[k].contacts) << "step " << k;
    steps_in_contact += every_step[k].contacts.empty() ? 0 : 1;
  }
  // The collision lasts about 2.6 T_n = 130 steps, and ends within the run.
  EXPECT_GT(steps_in_contact, 100);
  EXPECT_TRUE(every_step.back().contacts.empty());
}

TEST(ContactHistory, SurvivesSaveAndLoadInTheMiddleOfAContact) {
  const auto straight = collide_for(collision_kernel_setup(0.3), 200);
  const auto reloaded = collide_for(collision_kernel_setup(0.3), 200, 60);
  ASSERT_FALSE(straight[59].contacts.empty());
  EXPECT_NE(straight[59].contacts[0].force, 0.0);
  for (std::size_t k = 0; k < straight.size(); ++k) {
    ASSERT_EQ(straight[k].position, reloaded[k].position) << "step " << k;
    ASSERT_EQ(straight[k].velocity, reloaded[k].velocity) << "step " << k;
    ASSERT_EQ(straight[k].contacts, reloaded[k].contacts) << "step " << k;
  }
}

TEST(ContactHistory, DroppingTheHistoryMidContactChangesTheOutcome) {
  // The control for the two tests above: a reload that loses f is detected.
  auto kernel = make_kernel("oracle", collision_kernel_setup(0.3));
  SystemState state;
  state.position = {Vec3(19.0, 20.0, 20.0), Vec3(21.0, 20.0, 20.0)};
  state.velocity = {Vec3(0.01, 0.0, 0.0), Vec3(-0.01, 0.0, 0.0)};
  kernel->load(state);
  for (int k = 0; k < 60; ++k) kernel->step(false);
  kernel->save(state);
  state.contacts.clear();
  kernel->load(state);
  for (int k = 60; k < 200; ++k) kernel->step(false);
  kernel->save(state);
  const auto straight = collide_for(collision_kernel_setup(0.3), 200);
  EXPECT_GT((state.velocity[0] - straight.back().velocity[0]).norm(), 1e-4);
}

TEST(Collision, RejectsBadParametersNamingTheValue) {
  EXPECT_THROW((void)simulate_collision({ContactModel::series, -0.1}), std::invalid_argument);
  EXPECT_THROW((void)simulate_collision({ContactModel::series, 0.3, 0.0}), std::invalid_argument);
  EXPECT_THROW((void)simulate_collision({ContactModel::series, 0.3, -0.01}), std::invalid_argument);
  EXPECT_THROW((void)simulate_collision({ContactModel::series, 0.3, 0.02, 1.0}), std::invalid_argument);
  EXPECT_THROW((void)simulate_collision({ContactModel::parallel, 0.0}), std::invalid_argument);
  CollisionSetup unknown;
  unknown.kernel = "no-such-kernel";
  try {
    (void)simulate_collision(unknown);
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("no-such-kernel"), std::string::npos);
    EXPECT_NE(std::string(error.what()).find("oracle"), std::string::npos);
  }
}

}  // namespace
}  // namespace shearbench
