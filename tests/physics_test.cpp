// The shared physics definitions: Lees-Edwards images and wraps, the approach
// increment and the contact-law updates.

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include <shearbench/physics/contact_law.hpp>
#include <shearbench/physics/lees_edwards.hpp>
#include <shearbench/physics/list_staleness.hpp>
#include <shearbench/physics/pair_geometry.hpp>

namespace shearbench {
namespace {

TEST(LeesEdwards, OffsetIsShearTimesSideTimesTimeModuloSide) {
  const LeesEdwardsBox box{10.0, 0.3};
  EXPECT_DOUBLE_EQ(box.offset(0, 0.1), 0.0);
  EXPECT_NEAR(box.offset(100, 0.1), std::fmod(0.3 * 10.0 * 10.0, 10.0), 1e-12);
  const LeesEdwardsBox backwards{10.0, -0.3};
  EXPECT_GE(backwards.offset(7, 0.1), 0.0);
  EXPECT_LT(backwards.offset(7, 0.1), 10.0);
  // Between wraps, where an offset of 0 would be wrong (the cases above are
  // at a wrap or only bounded): gamma L t = 11.1 -> 1.1, and -2.1 -> 7.9.
  EXPECT_NEAR(box.offset(37, 0.1), 1.1, 1e-12);
  EXPECT_NEAR(backwards.offset(7, 0.1), 7.9, 1e-12);
  // Just before and just after a wrap: close to L, then close to 0.
  EXPECT_NEAR(box.offset(333, 0.1), 9.9, 1e-12);
  EXPECT_NEAR(box.offset(334, 0.1), 0.2, 1e-12);
}

TEST(LeesEdwards, MinimumImageAcrossTheShearedBoundaryUsesTheShiftedImage) {
  const LeesEdwardsBox box{10.0, 0.1};
  const double offset = 3.0;
  // i near the bottom, j near the top: j's nearest image is in the cell below,
  // displaced by -offset in x.
  const Vec3 xi(5.0, 5.0, 0.5), xj(8.0, 5.0, 9.7);
  const Separation sep = minimum_image(box, offset, xj - xi);
  EXPECT_EQ(sep.image_z, 1);
  EXPECT_NEAR(sep.vector.z(), -0.8, 1e-12);
  EXPECT_NEAR(sep.vector.x(), 0.0, 1e-12);  // 8 - 3 - 5
  const Vec3 dv = image_relative_velocity(box, Vec3(0.05, 0, 0), Vec3(0.97, 0, 0), sep.image_z);
  // The image of j moves with v_j - gamma L: relative velocity 0.97 - 1 - 0.05.
  EXPECT_NEAR(dv.x(), -0.08, 1e-12);
}

TEST(LeesEdwards, WrapShiftsPositionAndVelocityByTheImage) {
  const LeesEdwardsBox box{10.0, 0.2};
  Vec3 x(9.0, 1.0, 10.25), v(2.05, 0.0, 0.1);
  EXPECT_EQ(wrap_into_box(box, 4.0, x, v), 1);
  EXPECT_NEAR(x.z(), 0.25, 1e-12);
  EXPECT_NEAR(x.x(), 5.0, 1e-12);
  EXPECT_NEAR(v.x(), 0.05, 1e-12);  // 2.05 - gamma L
  Vec3 y(9.0, 1.0, -0.5), w(0.0, 0.0, -0.1);
  EXPECT_EQ(wrap_into_box(box, 4.0, y, w), -1);
  EXPECT_NEAR(y.z(), 9.5, 1e-12);
  EXPECT_NEAR(y.x(), 3.0, 1e-12);  // 9 + 4 - 10
  EXPECT_NEAR(w.x(), 2.0, 1e-12);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(y[k], 0.0);
    EXPECT_LT(y[k], 10.0);
  }
}

TEST(PairGeometry, ApproachIncrementIsTheChangeOfDistanceWithoutCancellation) {
  const Vec3 d_new(1.3, -0.4, 0.9);
  const Vec3 dv(-0.7, 0.2, 0.3);
  for (const double dt : {1e-1, 1e-4, 1e-8}) {
    const double exact = (d_new - dv * dt).norm() - d_new.norm();  // loses digits at small dt
    const double approach = approach_increment(d_new, d_new.norm(), dv, dt);
    EXPECT_NEAR(approach, exact, 1e-15 + 1e-9 * std::fabs(exact)) << dt;
  }
  // Closing head-on at speed 1 over dt = 1e-10 gives exactly 1e-10 to round-off,
  // where the naive difference keeps only about six digits.
  const double tiny = approach_increment(Vec3(1.9, 0, 0), 1.9, Vec3(-1.0, 0, 0), 1e-10);
  EXPECT_NEAR(tiny / 1e-10, 1.0, 1e-14);
}

TEST(ContactLaw, SeriesUpdateIsTheExactExponentialSolution) {
  const ContactLaw law{2.0, 3.0, 2.0};  // T_r = 1.5
  const double dt = 0.4;
  const ContactUpdate<ContactModel::series> update(law, dt);
  const double h = dt / law.relaxation_time();
  // Constant approach rate s/dt: f' = K s/dt - f/T_r from f0.
  const double f0 = 0.7, s = 0.01;
  const double exact = f0 * std::exp(-h) + law.stiffness * law.relaxation_time() * (s / dt) * (1.0 - std::exp(-h));
  EXPECT_NEAR(update(f0, s, 0.5, false), exact, 1e-15);
  // A new contact counts only the approach after first touch.
  EXPECT_NEAR(update(0.0, 0.3, 0.1, true), update(0.0, 0.1, 0.1, false), 1e-15);
}

TEST(ContactLaw, SeriesUpdateStaysBoundedForStepsFarLongerThanTheRelaxationTime) {
  const ContactLaw law{1.0, 1e-6, 2.0};  // T_r = 1e-6
  const ContactUpdate<ContactModel::series> update(law, 0.1);
  double f = 1.0;
  for (int k = 0; k < 1000; ++k) f = update(f, 1e-3, 0.1, false);
  // Settles at the viscous force R v_n = K T_r s/dt.
  EXPECT_NEAR(f, law.stiffness * law.relaxation_time() * 1e-3 / 0.1, 1e-15);
}

TEST(ContactLaw, SeriesUpdateWithInfiniteDashpotIsAPureSpring) {
  const ContactLaw law{1.5, std::numeric_limits<double>::infinity(), 2.0};
  const ContactUpdate<ContactModel::series> update(law, 0.05);
  EXPECT_EQ(update.decay, 1.0);
  EXPECT_EQ(update.gain, 1.5);
}

TEST(ContactLaw, ParallelForceIsSpringPlusDashpot) {
  const ContactLaw law{2.0, 0.5, 2.0};
  const ContactUpdate<ContactModel::parallel> update(law, 0.1);
  EXPECT_NEAR(update(123.0, 0.01, 0.2, false), 2.0 * 0.2 + 0.5 * 0.01 / 0.1, 1e-15);
}

// T_n/T_r = sqrt(m/K) / (R/K) = sqrt(m K)/R (reference/PHYSICS.md section 2),
// in both directions, for dimensional m and K as well as the command line's 1.
TEST(ContactLaw, FromRatioAndRatioRoundTripAndMatchTheTimeScales) {
  for (const double mass : {1.0, 0.25, 7.5}) {
    for (const double stiffness : {1.0, 3.0, 1e4}) {
      for (const double ratio : {0.3, 0.542359960742, 1e-6, 2.5}) {
        const ContactLaw law = ContactLaw::from_ratio(stiffness, ratio, mass, 2.5);
        EXPECT_EQ(law.stiffness, stiffness);
        EXPECT_EQ(law.contact_distance, 2.5);
        EXPECT_DOUBLE_EQ(law.ratio(mass), ratio);
        // The definition itself: T_n = sqrt(m/K) over T_r = R/K.
        EXPECT_NEAR(std::sqrt(mass / stiffness) / law.relaxation_time(), ratio, 1e-14 * ratio);
        // And back from a dashpot.
        const ContactLaw given{stiffness, law.dashpot, 2.0};
        EXPECT_DOUBLE_EQ(ContactLaw::from_ratio(stiffness, given.ratio(mass), mass, 2.0).dashpot, law.dashpot);
      }
    }
  }
  // The command line's a = m = K = 1: R = 1/ratio exactly.
  EXPECT_EQ(ContactLaw::from_ratio(1.0, 0.3, 1.0, 2.0).dashpot, 1.0 / 0.3);
  // ratio 0 is the elastic limit, an infinite dashpot, and back.
  const ContactLaw elastic = ContactLaw::from_ratio(2.0, 0.0, 3.0, 2.0);
  EXPECT_TRUE(std::isinf(elastic.dashpot));
  EXPECT_EQ(elastic.ratio(3.0), 0.0);
}

TEST(ListStaleness, AffineMotionAloneDoesNotTriggerARebuildButShearStrainDoes) {
  EXPECT_FALSE(neighbour_list_may_be_stale(0.0, 1.0, 0.01, 2.0, 0.3));  // strain 0.01: 0.02 < 0.3
  EXPECT_TRUE(neighbour_list_may_be_stale(0.0, 20.0, 0.01, 2.0, 0.3));  // strain 0.2: 0.4 >= 0.3
  EXPECT_TRUE(neighbour_list_may_be_stale(0.15, 0.0, 0.0, 2.0, 0.3));   // two particles of 0.15 each
  EXPECT_FALSE(neighbour_list_may_be_stale(0.149, 0.0, 0.0, 2.0, 0.3));
}

}  // namespace
}  // namespace shearbench
