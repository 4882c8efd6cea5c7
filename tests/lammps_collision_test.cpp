// A head-on binary collision in shearbench-lammps (suite/lammps/examples/
// collision.in) against this suite's simulate_collision: the same scheme (each of
// the six, pair_style gran/series ... scheme NAME), so the same contact time and
// restitution to round-off, on 1 rank and with the contact split across 2 ranks.

#include <cmath>
#include <optional>
#include <ostream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <shearbench/harness/collision.hpp>

#include "lammps/lammps_support.hpp"

namespace shearbench {
namespace {

struct Outcome {
  std::optional<double> contact_time;
  double restitution = 0.0;
  bool split_across_ranks = false;  // the two atoms on different ranks while in contact
  int steps_in_contact = 0;
};

// The measurement of simulate_collision, on a dumped trajectory: touch and
// release interpolated linearly within the step, rebound speed from the
// half-step velocity v(t) + dt f(t) / (2 m) after the kick of the first step
// beyond r0: f(t) is 0 there, but for the release correction of the corrected
// events, which simulate_collision takes into the rebound likewise.
Outcome measure(const std::vector<lammps_test::DumpFrame>& frames, double dt, double approach_speed) {
  constexpr double r0 = 2.0;
  Outcome outcome;
  std::optional<double> touch;
  for (std::size_t n = 1; n < frames.size(); ++n) {
    const auto& a = frames[n].atoms;
    const auto& before = frames[n - 1].atoms;
    const double now = (a[1].position - a[0].position).norm();
    const double previous = (before[1].position - before[0].position).norm();
    const double step_start = static_cast<double>(n - 1) * dt;
    if (!touch && now < r0) {
      touch = step_start + dt * (previous - r0) / (previous - now);
    } else if (touch && now >= r0) {
      outcome.contact_time = step_start + dt * (r0 - previous) / (now - previous) - *touch;
      const Vec3 normal = (a[1].position - a[0].position) / now;
      const Vec3 v0 = a[0].velocity + 0.5 * dt * a[0].force, v1 = a[1].velocity + 0.5 * dt * a[1].force;
      outcome.restitution = (v1 - v0).dot(normal) / approach_speed;
      break;
    }
    if (touch) {
      ++outcome.steps_in_contact;
      if (a[0].rank != a[1].rank) outcome.split_across_ranks = true;
    }
  }
  return outcome;
}

struct Case {
  std::string model;  // deck's model: series, parallel, hooke
  double ratio;
  double dt;
  double phase;
  int ranks;
  std::string scheme = "exp-touch";  // gran/series only
};

std::string case_name(const Case& c) {
  std::string name = fmt::format("{}_ratio{}_dt{}_phase{}_ranks{}", c.model, c.ratio, c.dt, c.phase, c.ranks);
  if (c.scheme != "exp-touch") name += "_" + c.scheme;
  for (char& ch : name) {
    if (ch == '.' || ch == '-') ch = ch == '.' ? 'p' : '_';
  }
  return name;
}

void PrintTo(const Case& c, std::ostream* out) { *out << case_name(c); }

class LammpsCollision : public ::testing::TestWithParam<Case> {};

TEST_P(LammpsCollision, ContactTimeAndRestitutionEqualTheSuiteToRoundOff) {
  const Case c = GetParam();
  const auto folder = lammps_test::work_folder("collision_" + case_name(c));
  const std::string arguments = fmt::format(
      "-in {} -log log.txt -var model {} -var scheme {} -var ratio {:.17g} -var dt {:.17g} -var phase {:.17g}{}",
      SHEARBENCH_LAMMPS_EXAMPLES "/collision.in", c.model, c.scheme, c.ratio, c.dt, c.phase,
      c.ranks > 1 ? " -var px 2" : "");
  ASSERT_EQ(lammps_test::run_driver(folder, arguments, c.ranks), 0) << lammps_test::tail(folder / "screen.txt");

  const ContactModel model = c.model == "series" ? ContactModel::series : ContactModel::parallel;
  CollisionSetup setup{model, c.ratio, c.dt, c.phase};
  setup.scheme = parse_contact_scheme(c.scheme);
  const CollisionMeasurement suite = simulate_collision(setup);
  const Outcome lammps = measure(lammps_test::read_dump(folder / "collision.dump"), c.dt, suite.approach_speed);
  ASSERT_TRUE(suite.contact_time.has_value());
  ASSERT_TRUE(lammps.contact_time.has_value()) << "the pair did not separate within the dumped steps";
  EXPECT_GT(lammps.steps_in_contact, 50);
  EXPECT_NEAR(*lammps.contact_time / *suite.contact_time, 1.0, 1e-10)
      << fmt::format("T_c: LAMMPS {:.17g}, suite {:.17g}", *lammps.contact_time, *suite.contact_time);
  EXPECT_NEAR(lammps.restitution, suite.restitution, 1e-10)
      << fmt::format("e: LAMMPS {:.17g}, suite {:.17g}", lammps.restitution, suite.restitution);
  if (c.ranks > 1) {
    EXPECT_TRUE(lammps.split_across_ranks) << "the two spheres should sit on different ranks during the contact";
  }
  std::printf("%s: T_c LAMMPS %.17g suite %.17g (rel %.2g); e LAMMPS %.17g suite %.17g (diff %.2g)\n",
              case_name(c).c_str(), *lammps.contact_time, *suite.contact_time,
              *lammps.contact_time / *suite.contact_time - 1.0, lammps.restitution, suite.restitution,
              lammps.restitution - suite.restitution);
}

INSTANTIATE_TEST_SUITE_P(Decks, LammpsCollision,
                         ::testing::Values(Case{"series", 0.3, 0.02, 0.0, 1}, Case{"series", 0.1, 0.01, 0.37, 1},
                                           Case{"series", 0.5, 0.02, 0.81, 1}, Case{"series", 0.3, 0.02, 0.0, 2},
                                           Case{"series", 0.5, 0.02, 0.81, 2}, Case{"parallel", 2.0, 0.02, 0.5, 1},
                                           Case{"hooke", 2.0, 0.02, 0.5, 1}, Case{"hooke", 1.0, 0.01, 0.0, 2},
                                           // Every other scheme of gran/series; exp-event split across ranks too.
                                           Case{"series", 0.5, 0.02, 0.81, 1, "exp-event"},
                                           Case{"series", 0.5, 0.02, 0.81, 2, "exp-event"},
                                           Case{"series", 0.3, 0.02, 0.37, 1, "exp-step"},
                                           Case{"series", 0.3, 0.01, 0.37, 1, "euler-touch"},
                                           Case{"series", 0.45, 0.01, 0.6, 1, "euler-event"},
                                           Case{"series", 0.3, 0.01, 0.37, 1, "euler-step"}),
                         [](const ::testing::TestParamInfo<Case>& param_info) { return case_name(param_info.param); });

// The scheme keyword names its value and the choices: an unknown scheme, a
// corrected scheme for the parallel model, and explicit Euler beyond dt = 2 T_r
// (T_r = 1/ratio = 0.005 here) are refused before any step.
TEST(LammpsCollisionSchemes, AnUnusableSchemeIsRefusedByName) {
  struct Bad {
    std::string variables;
    std::string expected;
  };
  for (const Bad& bad : {Bad{"-var scheme rk4", "scheme = 'rk4' is unknown: choose one of exp-touch, exp-event"},
                         Bad{"-var model parallel -var ratio 2 -var scheme exp-event",
                             "scheme = 'exp-event' applies to the series model only"},
                         Bad{"-var ratio 200 -var scheme euler-touch", "dt <= 2 T_r = 0.01"}}) {
    const auto folder = lammps_test::work_folder("collision_bad_scheme");
    const int status = lammps_test::run_driver(
        folder, "-in " SHEARBENCH_LAMMPS_EXAMPLES "/collision.in -log none -var steps 5 " + bad.variables);
    EXPECT_NE(status, 0) << bad.variables;
    const std::string screen = lammps_test::tail(folder / "screen.txt");
    EXPECT_NE(screen.find(bad.expected), std::string::npos) << bad.variables << "\n" << screen;
  }
}

}  // namespace
}  // namespace shearbench
