// Every registered kernel against the oracle, on every thread count it allows:
// one step from random packings, force-only evaluation, short sheared trajectories, force history
// across list rebuilds in the middle of contacts, and a race test on a lattice.
//
// Comparisons are normwise: a field (positions, velocities, net forces, contact
// forces) differs from the oracle's by at most `rel` times the field's largest
// magnitude, component by component. A per-element relative test would be
// meaningless for components that are zero up to round-off (net forces of a
// particle whose contacts nearly cancel). Contact lists must hold the same pairs.
// Units: a = 1, m = 1, K = 1 (T_n = 1).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <ostream>
#include <random>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <gtest/gtest-spi.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/shear_run.hpp>

#include "support/kernel_cases.hpp"

namespace shearbench {
namespace {

using test::case_name;
using test::KernelCase;

// 1 and 2 threads against the oracle; more in KernelDeterminism (bitwise).
std::vector<KernelCase> kernel_cases() { return test::kernel_cases(/*with_oracle=*/false); }

// The relative tolerance of a kernel's one-step results against the oracle, the
// registry's crosscheck_tolerance: round-off of double (1e-12) for double
// kernels; kernels that compute in float state theirs (simd-float's 1e-5:
// kernels/simd/README.md). For simd-float the largest
// measured differences are 1.9e-6 after one step (the parallel model, N = 32,
// phi = 0.5: force and kick) and 4.5e-6 at step 60 of the exp-event trajectory,
// 2.25e-6 once divided by the growth factor below; its 1e-5 is 4.4 times the
// latter, so a float kernel five times less accurate fails (1.5e-6 was tried:
// it fails those cases).
double base_tolerance(const std::string& kernel) { return find_kernel(kernel).crosscheck_tolerance; }

// Trajectories diverge chaotically from round-off, so the tolerance grows with
// time, by a decade per 200 steps. Observed for `aos` (regrouped net-force sums
// only): 2e-16 after 20 steps, 3e-14 after 400, against a bound of 1e-10.
double growing_tolerance(double base, int steps) { return base * std::pow(10.0, steps / 200.0); }

constexpr double kShearRate = 0.02;  // gamma T_n of the sheared cases

// A sheared scene (or, with shear_rate = 0, a plain periodic one) packed for
// bare spheres (r0 = 2) but run with coated ones (r0 = 2 + 2h): every pair
// closer than the coated contact distance starts pre-compressed, in contact.
ShearScene scene_for(std::size_t particles, double phi, ContactModel model, double shear_rate) {
  ShearScene scene;
  scene.particles = particles;
  scene.volume_fraction = phi;
  scene.model = model;
  scene.law = {1.0, 1.0 / 0.3, 2.0};
  scene.shear_rate = shear_rate;
  scene.dt = 0.02;
  scene.packing_sweeps = 30;
  scene.seed = 7;
  scene.skin = 0.3;
  return scene;
}

struct Prepared {
  KernelSetup setup;
  SystemState state;
};

// Random packing, random velocity fluctuations, a time far from zero (so the
// Lees-Edwards offset is a fraction of L), coated contact distance, and some
// oracle steps so that contacts carry a history.
Prepared prepare(std::size_t particles, double phi, ContactModel model, int oracle_steps, double coated_r0 = 2.06,
                 std::uint64_t seed = 11, double shear_rate = kShearRate) {
  ShearScene scene = scene_for(particles, phi, model, shear_rate);
  SystemState state = initial_shear_state(validate(scene));
  KernelSetup setup = scene.kernel_setup();
  setup.law.contact_distance = coated_r0;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> fluctuation(0.0, 0.05);
  for (Vec3& v : state.velocity) v += Vec3(fluctuation(rng), fluctuation(rng), fluctuation(rng));
  state.step = 123457;
  auto oracle = make_kernel("oracle", setup);
  oracle->load(state);
  for (int s = 0; s < oracle_steps; ++s) oracle->step(false);
  oracle->save(state);
  return {setup, state};
}

double max_norm(const std::vector<Vec3>& field) {
  double m = 0.0;
  for (const Vec3& v : field) m = std::max(m, v.cwiseAbs().maxCoeff());
  return m;
}

// Largest component-wise difference over the field's largest magnitude.
double normwise_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double diff = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) diff = std::max(diff, (a[k] - b[k]).cwiseAbs().maxCoeff());
  const double scale = std::max(max_norm(a), max_norm(b));
  return scale > 0.0 ? diff / scale : diff;
}

// Positions compared through the minimum image, so that a particle wrapped in
// one run and not (yet) in the other by a round-off difference at a face is not
// counted as a difference of L.
double position_difference(const LeesEdwardsBox& box, double offset, const SystemState& a, const SystemState& b) {
  double diff = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    diff = std::max(diff, minimum_image(box, offset, a.position[k] - b.position[k]).vector.cwiseAbs().maxCoeff());
  }
  return diff / box.side;
}

// Velocities relative to the mean flow, which do not jump at a z wrap.
std::vector<Vec3> peculiar_velocities(const LeesEdwardsBox& box, const SystemState& s) {
  std::vector<Vec3> w(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) {
    w[k] = s.velocity[k];
    w[k].x() -= box.shear_rate * s.position[k].z();
  }
  return w;
}

struct ContactComparison {
  bool same_pairs = true;
  std::size_t oracle_contacts = 0;
  std::size_t kernel_contacts = 0;
  std::string first_mismatch;
  double force_difference = 0.0;  // normwise, over the largest |f|
};

// A pair found by one side only is a mismatch unless its force is below
// `unmatched` times the largest force: a kernel in reduced precision may round a
// pair at r = r0 to the other side, where f is ~0.
ContactComparison compare_contacts(const SystemState& oracle, const SystemState& kernel, double unmatched = 0.0) {
  ContactComparison c;
  c.oracle_contacts = oracle.contacts.size();
  c.kernel_contacts = kernel.contacts.size();
  auto sorted = [](std::vector<ContactRecord> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  const std::vector<ContactRecord> a = sorted(oracle.contacts), b = sorted(kernel.contacts);
  double scale = 0.0, diff = 0.0;
  for (const ContactRecord& r : a) scale = std::max(scale, std::fabs(r.force));
  for (const ContactRecord& r : b) scale = std::max(scale, std::fabs(r.force));
  auto unmatched_pair = [&](const char* side, const ContactRecord& r) {
    if (std::fabs(r.force) < unmatched * scale) return;
    if (c.same_pairs)
      c.first_mismatch = std::string(side) + " only: " + std::to_string(r.i) + "-" + std::to_string(r.j);
    c.same_pairs = false;
  };
  std::size_t ia = 0, ib = 0;
  while (ia < a.size() || ib < b.size()) {
    if (ib == b.size() || (ia < a.size() && a[ia] < b[ib])) {
      unmatched_pair("oracle", a[ia]);
      ++ia;
    } else if (ia == a.size() || b[ib] < a[ia]) {
      unmatched_pair("kernel", b[ib]);
      ++ib;
    } else {
      diff = std::max(diff, std::fabs(a[ia].force - b[ib].force));
      ++ia;
      ++ib;
    }
  }
  c.force_difference = scale > 0.0 ? diff / scale : diff;
  return c;
}

// Velocity change over the last step with the jump of a z wrap taken out: the
// kick dt F / m by the net force at the step before, as each kernel computed it.
std::vector<Vec3> kicks(const LeesEdwardsBox& box, const SystemState& before, const SystemState& after) {
  std::vector<Vec3> kick(before.size());
  for (std::size_t k = 0; k < before.size(); ++k) {
    kick[k] = after.velocity[k] - before.velocity[k];
    const double dz = after.position[k].z() - before.position[k].z();
    if (dz > box.side / 2) kick[k].x() -= box.image_velocity();  // wrapped downwards through z = 0
    if (dz < -box.side / 2) kick[k].x() += box.image_velocity();
  }
  return kick;
}

double matrix_difference(const Mat3& a, const Mat3& b) {
  const double scale = std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff());
  const double diff = (a - b).cwiseAbs().maxCoeff();
  return scale > 0.0 ? diff / scale : diff;
}

class KernelCrosscheck : public ::testing::TestWithParam<KernelCase> {
 protected:
  [[nodiscard]] std::unique_ptr<Kernel> make(KernelSetup setup) const {
    setup.threads = GetParam().threads;
    return make_kernel(GetParam().name, setup);
  }
  [[nodiscard]] double tolerance() const { return base_tolerance(GetParam().name); }
};

struct OneStepCase {
  std::size_t particles;
  double phi;
};

// Relative 1e-12 for double kernels (see base_tolerance).
TEST_P(KernelCrosscheck, OneStepMatchesTheOracleToRoundOff) {
  // 32 particles give a 2-cell grid, where the stencil wraps onto itself.
  const OneStepCase cases[] = {{500, 0.3}, {500, 0.5}, {500, 0.64}, {32, 0.5}};
  const double rel = tolerance();
  for (const ContactModel model : {ContactModel::series, ContactModel::parallel}) {
    for (const OneStepCase& c : cases) {
      SCOPED_TRACE(std::string(to_string(model)) + " N = " + std::to_string(c.particles) +
                   " phi = " + std::to_string(c.phi));
      const Prepared p = prepare(c.particles, c.phi, model, 25);
      ASSERT_GT(p.state.contacts.size(), 0u) << "the prepared state must have contacts with history";
      auto oracle = make_kernel("oracle", p.setup);
      auto kernel = make(p.setup);
      oracle->load(p.state);
      kernel->load(p.state);

      // Load and save give the state back unchanged.
      SystemState round_trip;
      kernel->save(round_trip);
      EXPECT_EQ(round_trip.step, p.state.step);
      EXPECT_EQ(round_trip.position, p.state.position);
      EXPECT_EQ(round_trip.velocity, p.state.velocity);
      EXPECT_EQ(round_trip.contacts, p.state.contacts);

      const StepSample so = oracle->step(true);
      const StepSample sk = kernel->step(true);
      SystemState o1, k1;
      oracle->save(o1);
      kernel->save(k1);
      const double offset = p.setup.box.offset(o1.step, p.setup.dt);
      EXPECT_EQ(k1.step, o1.step);
      EXPECT_LE(position_difference(p.setup.box, offset, o1, k1), rel);
      EXPECT_LE(normwise_difference(o1.velocity, k1.velocity), rel);
      const ContactComparison cc = compare_contacts(o1, k1, rel);
      EXPECT_TRUE(cc.same_pairs) << cc.first_mismatch << " (" << cc.oracle_contacts << " vs " << cc.kernel_contacts
                                 << " contacts)";
      EXPECT_LE(cc.force_difference, rel);
      EXPECT_TRUE(std::is_sorted(k1.contacts.begin(), k1.contacts.end()));
      for (const ContactRecord& r : k1.contacts) EXPECT_LT(r.i, r.j);
      EXPECT_EQ(sk.contacts, so.contacts);
      EXPECT_LE(matrix_difference(so.contact_virial, sk.contact_virial), rel);
      EXPECT_LE(matrix_difference(so.kinetic, sk.kinetic), rel);

      // The net forces after the step show in the next kick.
      oracle->step(false);
      kernel->step(false);
      SystemState o2, k2;
      oracle->save(o2);
      kernel->save(k2);
      const std::vector<Vec3> kick_oracle = kicks(p.setup.box, o1, o2);
      ASSERT_GT(max_norm(kick_oracle), 0.0);
      EXPECT_LE(normwise_difference(kick_oracle, kicks(p.setup.box, k1, k2)), rel);
    }
  }
}

// Steps the oracle and `kernel` side by side from the same state, comparing
// them every 20 steps with a tolerance that grows with time.
void expect_trajectory_follows_the_oracle(const KernelSetup& setup, const SystemState& start, Kernel& kernel,
                                          double tolerance, int steps) {
  auto oracle = make_kernel("oracle", setup);
  oracle->load(start);
  kernel.load(start);
  constexpr int kEvery = 20;
  for (int s = 1; s <= steps; ++s) {
    const bool sampled = s % kEvery == 0;
    const StepSample so = oracle->step(sampled);
    const StepSample sk = kernel.step(sampled);
    if (!sampled) continue;
    SCOPED_TRACE("step " + std::to_string(s));
    const double bound = growing_tolerance(tolerance, s);
    SystemState o, k;
    oracle->save(o);
    kernel.save(k);
    const double offset = setup.box.offset(o.step, setup.dt);
    EXPECT_LE(position_difference(setup.box, offset, o, k), bound);
    EXPECT_LE(normwise_difference(peculiar_velocities(setup.box, o), peculiar_velocities(setup.box, k)), bound);
    const ContactComparison cc = compare_contacts(o, k, bound);
    EXPECT_TRUE(cc.same_pairs) << cc.first_mismatch;
    EXPECT_LE(cc.force_difference, bound);
    EXPECT_LE(matrix_difference(so.contact_virial, sk.contact_virial), bound);
    EXPECT_LE(matrix_difference(so.kinetic, sk.kinetic), bound);
    if (::testing::Test::HasFailure()) return;
  }
}

// Force-only evaluation (the benchmark's force_only rows): the contact law, the
// history update and the net forces at the current positions, with no kick,
// drift, wrap or rebuild. Evaluated twice, so that the second pass must read the
// history the first one wrote; then one step, whose kick shows the net forces
// of the second pass.
TEST_P(KernelCrosscheck, ForceOnlyEvaluationMatchesTheOracle) {
  const OneStepCase cases[] = {{500, 0.5}, {500, 0.64}, {32, 0.5}};
  const double rel = tolerance();
  for (const ContactModel model : {ContactModel::series, ContactModel::parallel}) {
    for (const OneStepCase& c : cases) {
      SCOPED_TRACE(std::string(to_string(model)) + " N = " + std::to_string(c.particles) +
                   " phi = " + std::to_string(c.phi));
      const Prepared p = prepare(c.particles, c.phi, model, 25);
      auto oracle = make_kernel("oracle", p.setup);
      auto kernel = make(p.setup);
      ASSERT_TRUE(kernel->supports_force_only()) << "every registered kernel has a force-only evaluation";
      oracle->load(p.state);
      kernel->load(p.state);
      const std::uint64_t updates_before = kernel->counters().contact_updates;
      for (int pass = 0; pass < 2; ++pass) {
        oracle->evaluate_forces();
        kernel->evaluate_forces();
      }
      SystemState o, k;
      oracle->save(o);
      kernel->save(k);
      // Nothing moved, no step was counted.
      EXPECT_EQ(k.step, p.state.step);
      EXPECT_EQ(k.position, p.state.position);
      EXPECT_EQ(k.velocity, p.state.velocity);
      EXPECT_EQ(kernel->counters().contact_updates - updates_before, 2 * o.contacts.size());
      // The histories advanced twice, as the oracle's did.
      const ContactComparison cc = compare_contacts(o, k, rel);
      EXPECT_TRUE(cc.same_pairs) << cc.first_mismatch << " (" << cc.oracle_contacts << " vs " << cc.kernel_contacts
                                 << " contacts)";
      EXPECT_LE(cc.force_difference, rel);
      if (model == ContactModel::series) {
        const ContactComparison advanced = compare_contacts(p.state, k);
        EXPECT_GT(advanced.force_difference, 1e3 * rel) << "force-only evaluation must advance the history";
      }
      // The net forces of the last evaluation show in the next kick.
      oracle->step(false);
      kernel->step(false);
      SystemState o1, k1;
      oracle->save(o1);
      kernel->save(k1);
      const std::vector<Vec3> kick_oracle = kicks(p.setup.box, o, o1);
      ASSERT_GT(max_norm(kick_oracle), 0.0);
      EXPECT_LE(normwise_difference(kick_oracle, kicks(p.setup.box, k, k1)), rel);
    }
  }
}

TEST_P(KernelCrosscheck, ShortShearedTrajectoryFollowsTheOracle) {
  for (const ContactModel model : {ContactModel::series, ContactModel::parallel}) {
    SCOPED_TRACE(std::string(to_string(model)));
    const Prepared p = prepare(500, 0.55, model, 0);
    auto kernel = make(p.setup);
    expect_trajectory_follows_the_oracle(p.setup, p.state, *kernel, tolerance(), 400);
    EXPECT_GT(kernel->counters().rebuilds, 1u) << "the trajectory should cross list rebuilds";
  }
}

// Across a wrap of the Lees-Edwards offset (from just below L to just above
// 0): the image across the z boundary jumps by L in x there, which a kernel
// must see as the same image. 30 steps after the start gamma t passes 50.
TEST_P(KernelCrosscheck, TrajectoryAcrossAnOffsetWrapFollowsTheOracle) {
  Prepared p = prepare(2000, 0.6, ContactModel::series, 0);
  p.state.step = 124970;  // gamma dt = 4e-4: the offset wraps at step 125000
  const double before = p.setup.box.offset(p.state.step, p.setup.dt);
  const double after = p.setup.box.offset(p.state.step + 100, p.setup.dt);
  ASSERT_GT(before, 0.95 * p.setup.box.side);
  ASSERT_LT(after, 0.05 * p.setup.box.side);
  auto kernel = make(p.setup);
  expect_trajectory_follows_the_oracle(p.setup, p.state, *kernel, tolerance(), 100);
}

// A negative control for the comparisons above: a kernel that loses one
// contact (its force and history) when it loads a state must fail them.
class DroppedContactKernel final : public Kernel {
 public:
  explicit DroppedContactKernel(std::unique_ptr<Kernel> inner) : inner_(std::move(inner)) {}
  [[nodiscard]] std::string_view name() const noexcept override { return inner_->name(); }
  void load(const SystemState& state) override {
    SystemState dropped = state;
    // The contact with the largest force, so that the loss is not round-off.
    const auto largest = std::max_element(
        dropped.contacts.begin(), dropped.contacts.end(),
        [](const ContactRecord& a, const ContactRecord& b) { return std::fabs(a.force) < std::fabs(b.force); });
    if (largest != dropped.contacts.end()) dropped.contacts.erase(largest);
    inner_->load(dropped);
  }
  void save(SystemState& state) const override { inner_->save(state); }
  StepSample step(bool sample) override { return inner_->step(sample); }
  [[nodiscard]] KernelCounters counters() const override { return inner_->counters(); }
  [[nodiscard]] KernelPhaseTimes phase_times() const override { return inner_->phase_times(); }
  [[nodiscard]] std::size_t grid_cells() const noexcept override { return inner_->grid_cells(); }
  [[nodiscard]] bool supports_force_only() const noexcept override { return inner_->supports_force_only(); }
  void evaluate_forces() override { inner_->evaluate_forces(); }

 private:
  std::unique_ptr<Kernel> inner_;
};

TEST_P(KernelCrosscheck, NegativeControlAKernelThatLosesAContactFailsTheComparison) {
  const Prepared p = prepare(500, 0.55, ContactModel::series, 25);
  ASSERT_GT(p.state.contacts.size(), 0u);
  DroppedContactKernel dropping(make(p.setup));
  ::testing::TestPartResultArray failures;
  {
    const ::testing::ScopedFakeTestPartResultReporter intercept(
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &failures);
    expect_trajectory_follows_the_oracle(p.setup, p.state, dropping, tolerance(), 20);
  }
  EXPECT_GT(failures.size(), 0) << "the comparison did not see a lost contact";
}

// Without shear every kernel must take the plain periodic minimum image and
// relative velocity (soa and simd are instantiated without any Lees-Edwards
// work then: soa_engine.hpp). The offset the step count would give under shear
// is large here (step 123457), so a kernel that applied it anyway would find
// other pairs across the z boundary; contacts across it are checked to exist.
TEST_P(KernelCrosscheck, UnshearedBoxFollowsTheOracle) {
  for (const ContactModel model : {ContactModel::series, ContactModel::parallel}) {
    SCOPED_TRACE(std::string(to_string(model)));
    const Prepared p = prepare(500, 0.55, model, 25, 2.06, 11, 0.0);
    ASSERT_EQ(p.setup.box.shear_rate, 0.0);
    ASSERT_GT(p.state.contacts.size(), 0u) << "the prepared state must have contacts with history";
    const double side = p.setup.box.side;
    auto across_z = [&](const SystemState& s) {
      std::size_t n = 0;
      for (const ContactRecord& c : s.contacts) n += std::fabs(s.position[c.j].z() - s.position[c.i].z()) > side / 2;
      return n;
    };
    EXPECT_GT(across_z(p.state), 0u) << "no contact across the z boundary to test the image on";

    // Force-only evaluation (its own instantiation), twice.
    auto oracle = make_kernel("oracle", p.setup);
    auto kernel = make(p.setup);
    oracle->load(p.state);
    kernel->load(p.state);
    for (int pass = 0; pass < 2; ++pass) {
      oracle->evaluate_forces();
      kernel->evaluate_forces();
    }
    SystemState o, k;
    oracle->save(o);
    kernel->save(k);
    const ContactComparison cc = compare_contacts(o, k, tolerance());
    EXPECT_TRUE(cc.same_pairs) << cc.first_mismatch << " (" << cc.oracle_contacts << " vs " << cc.kernel_contacts
                               << " contacts)";
    EXPECT_LE(cc.force_difference, tolerance());

    // Full steps, across list rebuilds.
    auto stepped = make(p.setup);
    expect_trajectory_follows_the_oracle(p.setup, p.state, *stepped, tolerance(), 400);
    EXPECT_GT(stepped->counters().rebuilds, 1u) << "the trajectory should cross list rebuilds";
    SystemState final_state;
    stepped->save(final_state);
    EXPECT_GT(across_z(final_state), 0u);
  }
}

// Every contact scheme the kernel implements, over a trajectory in which many
// contacts start and end (the corrected events act only then); the others are
// refused by name.
TEST_P(KernelCrosscheck, EveryContactSchemeItImplementsFollowsTheOracle) {
  const KernelInfo& info = find_kernel(GetParam().name);
  Prepared p = prepare(500, 0.55, ContactModel::series, 0);
  p.setup.law.dashpot = 1.0 / 0.45;  // T_n/T_r = 0.45: a large tension at release
  int implemented = 0;
  for (const NamedScheme& named : kContactSchemes) {
    SCOPED_TRACE(std::string(named.name));
    KernelSetup setup = p.setup;
    setup.scheme = named.scheme;
    if (!implements(info, named.scheme)) {
      EXPECT_THROW(
          {
            try {
              (void)make(setup);
            } catch (const std::invalid_argument& e) {
              EXPECT_NE(std::string(e.what()).find("is not implemented by kernel"), std::string::npos) << e.what();
              throw;
            }
          },
          std::invalid_argument);
      continue;
    }
    ++implemented;
    auto kernel = make(setup);
    expect_trajectory_follows_the_oracle(setup, p.state, *kernel, tolerance(), 120);
  }
  EXPECT_GE(implemented, 2) << "every kernel takes both force updates of the plain events";
}

// Contacts of the series model last about 110 steps here; with a skin of 0.02
// (and of 0: a rebuild every step) the list is rebuilt many times within each
// contact. A lost or reset history would change f at once by far more than the
// tolerance.
TEST_P(KernelCrosscheck, HistorySurvivesRebuildsInTheMiddleOfContacts) {
  for (const double skin : {0.0, 0.02}) {
    SCOPED_TRACE("skin " + std::to_string(skin));
    Prepared p = prepare(400, 0.55, ContactModel::series, 15);
    p.setup.skin = skin;
    auto oracle = make_kernel("oracle", p.setup);
    auto kernel = make(p.setup);
    oracle->load(p.state);
    kernel->load(p.state);
    std::set<std::pair<std::uint32_t, std::uint32_t>> alive;
    for (const ContactRecord& c : p.state.contacts) alive.insert({c.i, c.j});
    std::size_t kept_across_rebuilds = 0;
    for (int s = 1; s <= 100; ++s) {
      const std::uint64_t rebuilds_before = kernel->counters().rebuilds;
      oracle->step(false);
      kernel->step(false);
      SystemState o, k;
      oracle->save(o);
      kernel->save(k);
      const double bound = growing_tolerance(tolerance(), s);
      const ContactComparison cc = compare_contacts(o, k, bound);
      ASSERT_TRUE(cc.same_pairs) << "step " << s << ": " << cc.first_mismatch;
      ASSERT_LE(cc.force_difference, bound) << "step " << s;
      std::set<std::pair<std::uint32_t, std::uint32_t>> now;
      for (const ContactRecord& c : k.contacts) now.insert({c.i, c.j});
      if (kernel->counters().rebuilds > rebuilds_before) {
        for (const auto& pair : now) kept_across_rebuilds += alive.count(pair);
      }
      alive = std::move(now);
    }
    EXPECT_GE(kernel->counters().rebuilds, skin == 0.0 ? 100u : 5u);
    EXPECT_GT(kept_across_rebuilds, 100u) << "contacts should have lived through rebuilds";
  }
}

// Two particles meet head-on while the list is rebuilt every step (skin 0); the
// whole collision, force by force, must equal the oracle's.
TEST_P(KernelCrosscheck, HeadOnCollisionWithARebuildEveryStepMatchesTheOracle) {
  KernelSetup setup;
  setup.model = ContactModel::series;
  setup.law = {1.0, 1.0 / 0.3, 2.0};
  setup.dt = 0.02;
  setup.box = {12.0, 0.0};
  setup.skin = 0.0;
  SystemState state;
  state.position = {Vec3(5.0, 6.0, 6.0), Vec3(7.1, 6.0, 6.0), Vec3(1.0, 1.0, 1.0)};
  state.velocity = {Vec3(0.1, 0.0, 0.0), Vec3(-0.1, 0.0, 0.0), Vec3::Zero()};
  auto oracle = make_kernel("oracle", setup);
  auto kernel = make(setup);
  oracle->load(state);
  kernel->load(state);
  // f of pair 0-1 at every step, 0 when apart, from both.
  std::vector<double> oracle_force, kernel_force;
  auto pair_force = [](const SystemState& s) {
    for (const ContactRecord& c : s.contacts) {
      if (c.i == 0 && c.j == 1) return c.force;
    }
    return 0.0;
  };
  int contact_steps = 0;
  for (int s = 0; s < 300; ++s) {
    oracle->step(false);
    kernel->step(false);
    SystemState o, k;
    oracle->save(o);
    kernel->save(k);
    ASSERT_LE(k.contacts.size(), 1u) << "step " << s;
    if (!o.contacts.empty()) ++contact_steps;
    oracle_force.push_back(pair_force(o));
    kernel_force.push_back(pair_force(k));
  }
  EXPECT_GT(contact_steps, 50);
  double largest = 0.0, difference = 0.0;
  for (std::size_t s = 0; s < oracle_force.size(); ++s) {
    largest = std::max(largest, std::fabs(oracle_force[s]));
    difference = std::max(difference, std::fabs(kernel_force[s] - oracle_force[s]));
  }
  EXPECT_LE(difference, tolerance() * largest) << "largest difference of f over the collision";
  EXPECT_GE(kernel->counters().rebuilds, 300u);
}

// A simple cubic lattice, spacing 31/16 (exact in binary, so every pair has
// bitwise the same separation), overlapping with r0 = 2, all pairs carrying the
// same history and no velocity: every particle's net force is exactly zero, so a
// lost update from a write race shows as a non-zero velocity.
TEST_P(KernelCrosscheck, LatticeNetForcesAreExactlyZeroWithoutRaces) {
  constexpr int kSide = 16;
  constexpr double kSpacing = 31.0 / 16.0;
  for (const ContactModel model : {ContactModel::series, ContactModel::parallel}) {
    SCOPED_TRACE(std::string(to_string(model)));
    KernelSetup setup;
    setup.model = model;
    setup.law = {1.0, 1.0 / 0.3, 2.0};
    setup.dt = 0.02;
    setup.box = {kSide * kSpacing, 0.0};
    setup.skin = 0.3;
    SystemState state;
    auto index = [](int x, int y, int z) { return static_cast<std::uint32_t>((z * kSide + y) * kSide + x); };
    for (int z = 0; z < kSide; ++z)
      for (int y = 0; y < kSide; ++y)
        for (int x = 0; x < kSide; ++x) {
          state.position.emplace_back((x + 0.5) * kSpacing, (y + 0.5) * kSpacing, (z + 0.5) * kSpacing);
          state.velocity.emplace_back(Vec3::Zero());
        }
    for (int z = 0; z < kSide; ++z)
      for (int y = 0; y < kSide; ++y)
        for (int x = 0; x < kSide; ++x) {
          const std::uint32_t i = index(x, y, z);
          for (const std::uint32_t j :
               {index((x + 1) % kSide, y, z), index(x, (y + 1) % kSide, z), index(x, y, (z + 1) % kSide)}) {
            state.contacts.push_back({std::min(i, j), std::max(i, j), 0.05});
          }
        }
    std::sort(state.contacts.begin(), state.contacts.end());
    auto kernel = make(setup);
    kernel->load(state);
    for (int s = 0; s < 3; ++s) kernel->step(false);
    SystemState after;
    kernel->save(after);
    EXPECT_EQ(after.contacts.size(), state.contacts.size());
    std::size_t moved = 0;
    for (std::size_t k = 0; k < after.size(); ++k) {
      moved += after.velocity[k] != Vec3::Zero() || after.position[k] != state.position[k];
    }
    EXPECT_EQ(moved, 0u);
    const double f = after.contacts.front().force;
    for (const ContactRecord& c : after.contacts) ASSERT_EQ(c.force, f);
  }
}

INSTANTIATE_TEST_SUITE_P(RegisteredKernels, KernelCrosscheck, ::testing::ValuesIn(kernel_cases()), case_name);

// The crosschecks cover the registry: every registered kernel but the oracle, on
// 1 and 2 threads as far as it takes them, runs every KernelCrosscheck test. A
// kernel is crosschecked by its registration line alone, and one left out of the
// cases fails here.
TEST(KernelCrosscheckCoverage, EveryRegisteredKernelRunsEveryCrosscheck) {
  std::set<std::string> expected;
  for (const KernelInfo& info : registered_kernels()) {
    if (info.name == "oracle") continue;
    for (int t = 1; t <= std::min(info.max_threads, 2); ++t) {
      expected.insert(::testing::PrintToString(KernelCase{std::string(info.name), t}));
    }
  }
  // The instantiated tests, filtered out or not: per test, the cases it runs on.
  std::map<std::string, std::set<std::string>> cases_of_test;
  const ::testing::UnitTest& unit = *::testing::UnitTest::GetInstance();
  for (int i = 0; i < unit.total_test_suite_count(); ++i) {
    const ::testing::TestSuite& suite = *unit.GetTestSuite(i);
    if (std::string_view(suite.name()) != "RegisteredKernels/KernelCrosscheck") continue;
    for (int j = 0; j < suite.total_test_count(); ++j) {
      const ::testing::TestInfo& test = *suite.GetTestInfo(j);
      const std::string name = test.name();
      ASSERT_NE(test.value_param(), nullptr) << name;
      cases_of_test[name.substr(0, name.find('/'))].insert(test.value_param());
    }
  }
  ASSERT_GE(cases_of_test.size(), 10u) << "the KernelCrosscheck tests were not found";
  for (const auto& [test, cases] : cases_of_test) EXPECT_EQ(cases, expected) << test;
}

// Kernels that claim it give bitwise the same trajectory on every thread count,
// sheared and (their other instantiation) unsheared: 1 to 4 threads, so more
// threads than the 2 cores of the test machine (oversubscribed) and a thread
// count that splits the ranges unevenly.
TEST(KernelDeterminism, ThreadInvariantKernelsAreBitwiseIdenticalForEveryThreadCount) {
  for (const KernelInfo& info : registered_kernels()) {
    if (!info.thread_invariant || info.max_threads < 2) continue;
    for (const double shear_rate : {kShearRate, 0.0}) {
      SCOPED_TRACE(std::string(info.name) + " shear rate " + std::to_string(shear_rate));
      // Several thousand particles, so that every thread owns a real range.
      const Prepared p = prepare(4000, 0.6, ContactModel::series, 0, 2.06, 11, shear_rate);
      std::vector<SystemState> finals;
      std::vector<Mat3> virials;
      for (int t = 1; t <= std::min(info.max_threads, 4); ++t) {
        KernelSetup setup = p.setup;
        setup.threads = t;
        auto kernel = make_kernel(info.name, setup);
        kernel->load(p.state);
        Mat3 virial = Mat3::Zero();
        for (int s = 1; s <= 150; ++s) {
          const StepSample sample = kernel->step(s % 10 == 0);
          if (s % 10 == 0) virial += sample.contact_virial + sample.kinetic;
        }
        SystemState state;
        kernel->save(state);
        EXPECT_GE(kernel->counters().rebuilds, 2u);
        finals.push_back(std::move(state));
        virials.push_back(virial);
      }
      for (std::size_t t = 1; t < finals.size(); ++t) {
        EXPECT_EQ(finals[t].position, finals[0].position) << t + 1 << " threads";
        EXPECT_EQ(finals[t].velocity, finals[0].velocity) << t + 1 << " threads";
        EXPECT_EQ(finals[t].contacts, finals[0].contacts) << t + 1 << " threads";
        EXPECT_EQ(virials[t], virials[0]) << t + 1 << " threads";
      }
    }
  }
}

// A kernel run twice on one thread count gives the same result.
TEST_P(KernelCrosscheck, IsDeterministicForAGivenThreadCount) {
  const Prepared p = prepare(2000, 0.6, ContactModel::series, 0);
  std::vector<SystemState> runs;
  for (int r = 0; r < 2; ++r) {
    auto kernel = make(p.setup);
    kernel->load(p.state);
    for (int s = 0; s < 100; ++s) kernel->step(false);
    SystemState state;
    kernel->save(state);
    runs.push_back(std::move(state));
  }
  EXPECT_EQ(runs[1].position, runs[0].position);
  EXPECT_EQ(runs[1].velocity, runs[0].velocity);
  EXPECT_EQ(runs[1].contacts, runs[0].contacts);
}

}  // namespace
}  // namespace shearbench
