// Write races and thread-count dependence of the threaded kernels, the
// `cells-coloured` kernel against the oracle on grids of every shape it must
// handle (odd and even cells per side, tiny grids, Lees-Edwards offsets that are
// not a multiple of the cell width, offsets wrapping between rebuilds), and the
// benchmark-only race-avoidance variants against their serial reference.
//
// Race test: a simple cubic lattice at a spacing just below r0, every
// pair overlapping and carrying the same history, no shear, no velocity. Every
// separation is exact in binary (spacing 31/16), so each particle's six pair
// forces are exactly +-f along the axes and its net force is exactly zero in
// any summation order; a lost or doubled update from a write race leaves +-f,
// which shows as a non-zero velocity after the next kick.
// Units: a = 1, m = 1, K = 1 (T_n = 1).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/race_variants/pair_accumulation.hpp>

#include "support/kernel_cases.hpp"

namespace shearbench {
namespace {

// Kernels that claim bitwise identical results for every thread count.

// Cells per side of the `cells-coloured` grid (coloured_grid.cpp): the test
// states which parities and sizes its cases cover.
int coloured_cells_per_side(double side, double reach) {
  return std::max(2, static_cast<int>(std::floor(side / (reach * (1.0 + 1e-10)))));
}

struct LatticeCase {
  int side;     // lattice sites per side
  double skin;  // 0: rebuilt every step
};

SystemState lattice_state(int side, double spacing, double history) {
  SystemState state;
  auto index = [side](int x, int y, int z) { return static_cast<std::uint32_t>((z * side + y) * side + x); };
  for (int z = 0; z < side; ++z)
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) {
        state.position.emplace_back((x + 0.5) * spacing, (y + 0.5) * spacing, (z + 0.5) * spacing);
        state.velocity.emplace_back(Vec3::Zero());
      }
  for (int z = 0; z < side; ++z)
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) {
        const std::uint32_t i = index(x, y, z);
        for (const std::uint32_t j :
             {index((x + 1) % side, y, z), index(x, (y + 1) % side, z), index(x, y, (z + 1) % side)}) {
          state.contacts.push_back({std::min(i, j), std::max(i, j), history});
        }
      }
  std::sort(state.contacts.begin(), state.contacts.end());
  return state;
}

TEST(KernelRace, LatticeNetForcesStayExactlyZeroOnEveryKernelAndThreadCount) {
  constexpr double kSpacing = 31.0 / 16.0;
  constexpr double kR0 = 2.0;
  // Odd and even grids of cells-coloured, with a skin and rebuilt every step.
  const LatticeCase cases[] = {{16, 0.3}, {12, 0.3}, {16, 0.0}, {13, 0.0}};  // 13, 10, 15, 12 cells
  bool odd = false, even = false;
  for (const LatticeCase& c : cases) {
    const int n = coloured_cells_per_side(c.side * kSpacing, kR0 + c.skin);
    (n % 2 ? odd : even) = true;
  }
  ASSERT_TRUE(odd && even) << "the lattices should give odd and even cell counts";

  for (const KernelInfo& info : registered_kernels()) {
    for (int threads = 1; threads <= std::min(info.max_threads, 2); ++threads) {
      for (const ContactModel model : {ContactModel::series, ContactModel::parallel}) {
        for (const LatticeCase& c : cases) {
          SCOPED_TRACE(std::string(info.name) + " on " + std::to_string(threads) + " threads, " +
                       std::string(to_string(model)) + ", lattice " + std::to_string(c.side) + "^3, skin " +
                       std::to_string(c.skin));
          if (info.name == "oracle" && c.side > 13) continue;  // all-pairs: one small lattice is enough
          KernelSetup setup;
          setup.model = model;
          setup.law = {1.0, 1.0 / 0.3, kR0};
          setup.dt = 0.02;
          setup.box = {c.side * kSpacing, 0.0};
          setup.skin = c.skin;
          setup.threads = threads;
          const SystemState state = lattice_state(c.side, kSpacing, 0.05);
          // Races are intermittent: several fresh runs of several steps each.
          for (int repeat = 0; repeat < 3; ++repeat) {
            auto kernel = make_kernel(info.name, setup);
            kernel->load(state);
            for (int s = 1; s <= 4; ++s) {
              const StepSample sample = kernel->step(s == 4);
              ASSERT_EQ(sample.contacts, state.contacts.size()) << "step " << s;
              SystemState after;
              kernel->save(after);
              std::size_t moved = 0;
              for (std::size_t k = 0; k < after.size(); ++k) {
                moved += after.velocity[k] != Vec3::Zero() || after.position[k] != state.position[k];
              }
              ASSERT_EQ(moved, 0u) << "particles with a non-zero net force after step " << s;
              ASSERT_EQ(after.contacts.size(), state.contacts.size());
              const double f = after.contacts.front().force;
              for (const ContactRecord& r : after.contacts) ASSERT_EQ(r.force, f);
            }
          }
        }
      }
    }
  }
}

// A sheared random packing: packed for bare spheres (r0 = 2) and run with a
// coated r0, so that it starts with overlapping pairs; velocity fluctuations;
// a time far from zero so that the Lees-Edwards offset is an arbitrary fraction
// of L (and of the cell width).
struct Prepared {
  KernelSetup setup;
  SystemState state;
};

Prepared sheared_box(std::size_t particles, double phi, double shear_rate, double skin, double coated_r0,
                     ContactModel model = ContactModel::series) {
  ShearScene scene;
  scene.particles = particles;
  scene.volume_fraction = phi;
  scene.model = model;
  scene.law = {1.0, 1.0 / 0.3, 2.0};
  scene.shear_rate = shear_rate;
  scene.dt = 0.02;
  scene.packing_sweeps = 20;
  scene.seed = 3;
  scene.skin = skin;
  scene.profile_bins = 8;
  Prepared p{scene.kernel_setup(), initial_shear_state(validate(scene))};
  p.setup.law.contact_distance = coated_r0;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> fluctuation(0.0, 0.05);
  for (Vec3& v : p.state.velocity) v += Vec3(fluctuation(rng), fluctuation(rng), fluctuation(rng));
  p.state.step = 123457;
  return p;
}

struct BoxCase {
  std::size_t particles;
  double phi;
  double skin;
  double r0;
};

std::string describe(const BoxCase& c, const KernelSetup& setup) {
  const int n = coloured_cells_per_side(setup.box.side, c.r0 + c.skin);
  return "N = " + std::to_string(c.particles) + " phi = " + std::to_string(c.phi) +
         " skin = " + std::to_string(c.skin) + " r0 = " + std::to_string(c.r0) + " (" + std::to_string(n) +
         " cells per side)";
}

// The Lees-Edwards offset of the prepared state is not a multiple of the cell width.
void expect_fractional_offset(const KernelSetup& setup, const BoxCase& c, std::uint64_t step) {
  const double width = setup.box.side / coloured_cells_per_side(setup.box.side, c.r0 + c.skin);
  const double cells = setup.box.offset(step, setup.dt) / width;
  EXPECT_GT(std::fabs(cells - std::nearbyint(cells)), 0.01) << "offset / cell width = " << cells;
}

// 1 to 4 threads: more than the test machine's 2 cores (oversubscribed) too.
TEST(KernelRace, ThreadInvariantKernelsAreBitwiseIdenticalOnOneToFourThreadsUnderShear) {
  // 12 (even, rebuilt every step), 11 (odd), 10 (even) cells per side.
  const BoxCase cases[] = {{2000, 0.6, 0.0, 2.0}, {2000, 0.6, 0.15, 2.0}, {2000, 0.6, 0.3, 2.06}};
  std::set<int> parities;
  for (const BoxCase& c : cases) {
    const Prepared p = sheared_box(c.particles, c.phi, 0.05, c.skin, c.r0);
    parities.insert(coloured_cells_per_side(p.setup.box.side, c.r0 + c.skin) % 2);
    expect_fractional_offset(p.setup, c, p.state.step);
    for (const KernelInfo& info : registered_kernels()) {
      if (!info.thread_invariant || info.max_threads < 2) continue;
      SCOPED_TRACE(std::string(info.name) + ", " + describe(c, p.setup));
      std::vector<SystemState> finals;
      std::vector<StepSample> sums;
      std::vector<KernelCounters> counters;
      for (int threads = 1; threads <= std::min(info.max_threads, 4); ++threads) {
        KernelSetup setup = p.setup;
        setup.threads = threads;
        auto kernel = make_kernel(info.name, setup);
        kernel->load(p.state);
        StepSample sum;
        sum.profile_velocity_sum.assign(setup.profile_bins, 0.0);
        sum.profile_count.assign(setup.profile_bins, 0.0);
        for (int s = 1; s <= 300; ++s) {
          const StepSample sample = kernel->step(s % 10 == 0);
          sum.contacts += sample.contacts;
          if (s % 10 != 0) continue;
          sum.contact_virial += sample.contact_virial;
          sum.kinetic += sample.kinetic;
          for (std::size_t b = 0; b < setup.profile_bins; ++b) {
            sum.profile_velocity_sum[b] += sample.profile_velocity_sum[b];
            sum.profile_count[b] += sample.profile_count[b];
          }
        }
        SystemState state;
        kernel->save(state);
        finals.push_back(std::move(state));
        sums.push_back(std::move(sum));
        counters.push_back(kernel->counters());
      }
      EXPECT_GT(finals[0].contacts.size(), 0u);
      EXPECT_GE(counters[0].rebuilds, 2u);
      for (std::size_t t = 1; t < finals.size(); ++t) {
        SCOPED_TRACE(std::to_string(t + 1) + " threads against 1");
        EXPECT_EQ(finals[t].position, finals[0].position);
        EXPECT_EQ(finals[t].velocity, finals[0].velocity);
        EXPECT_EQ(finals[t].contacts, finals[0].contacts);
        EXPECT_EQ(sums[t].contacts, sums[0].contacts);
        EXPECT_EQ(sums[t].contact_virial, sums[0].contact_virial);
        EXPECT_EQ(sums[t].kinetic, sums[0].kinetic);
        EXPECT_EQ(sums[t].profile_velocity_sum, sums[0].profile_velocity_sum);
        EXPECT_EQ(sums[t].profile_count, sums[0].profile_count);
        EXPECT_EQ(counters[t].rebuilds, counters[0].rebuilds);
        EXPECT_EQ(counters[t].contact_updates, counters[0].contact_updates);
      }
    }
  }
  EXPECT_EQ(parities.size(), 2u) << "the boxes should give odd and even cell counts";
}

// Normwise comparisons as in kernel_crosscheck_test.cpp: the largest
// component difference over the field's largest magnitude.
double normwise_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double diff = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    diff = std::max(diff, (a[k] - b[k]).cwiseAbs().maxCoeff());
    scale = std::max({scale, a[k].cwiseAbs().maxCoeff(), b[k].cwiseAbs().maxCoeff()});
  }
  return scale > 0.0 ? diff / scale : diff;
}

double position_difference(const LeesEdwardsBox& box, double offset, const SystemState& a, const SystemState& b) {
  double diff = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    diff = std::max(diff, minimum_image(box, offset, a.position[k] - b.position[k]).vector.cwiseAbs().maxCoeff());
  }
  return diff / box.side;
}

std::vector<Vec3> peculiar_velocities(const LeesEdwardsBox& box, const SystemState& s) {
  std::vector<Vec3> w(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) {
    w[k] = s.velocity[k];
    w[k].x() -= box.shear_rate * s.position[k].z();
  }
  return w;
}

// The kick of the last step (velocity change, z-wrap jump taken out): dt F / m
// by the net force that each kernel computed at the step before.
std::vector<Vec3> kicks(const LeesEdwardsBox& box, const SystemState& before, const SystemState& after) {
  std::vector<Vec3> kick(before.size());
  for (std::size_t k = 0; k < before.size(); ++k) {
    kick[k] = after.velocity[k] - before.velocity[k];
    const double dz = after.position[k].z() - before.position[k].z();
    if (dz > box.side / 2) kick[k].x() -= box.image_velocity();
    if (dz < -box.side / 2) kick[k].x() += box.image_velocity();
  }
  return kick;
}

// Same pairs, and the largest force difference over the largest |f|.
::testing::AssertionResult contacts_match(const SystemState& oracle, const SystemState& kernel, double rel) {
  if (oracle.contacts.size() != kernel.contacts.size()) {
    return ::testing::AssertionFailure() << oracle.contacts.size() << " oracle contacts, " << kernel.contacts.size()
                                         << " kernel contacts";
  }
  double diff = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < oracle.contacts.size(); ++k) {
    const ContactRecord& a = oracle.contacts[k];
    const ContactRecord& b = kernel.contacts[k];
    if (a.i != b.i || a.j != b.j) {
      return ::testing::AssertionFailure() << "pair " << a.i << "-" << a.j << " vs " << b.i << "-" << b.j;
    }
    diff = std::max(diff, std::fabs(a.force - b.force));
    scale = std::max({scale, std::fabs(a.force), std::fabs(b.force)});
  }
  const double d = scale > 0.0 ? diff / scale : diff;
  if (d > rel) return ::testing::AssertionFailure() << "contact forces differ by " << d << " > " << rel;
  return ::testing::AssertionSuccess();
}

double matrix_difference(const Mat3& a, const Mat3& b) {
  const double scale = std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff());
  const double diff = (a - b).cwiseAbs().maxCoeff();
  return scale > 0.0 ? diff / scale : diff;
}

// Odd, even and tiny grids of cells-coloured; the oracle's cost (all pairs)
// keeps N modest.
const BoxCase kOracleCases[] = {
    {1000, 0.5, 0.0, 2.06},  // 9 cells per side, rebuilt every step
    {1000, 0.5, 0.3, 2.06},  // 8
    {2000, 0.6, 0.15, 2.0},  // 11
    {108, 0.6, 0.3, 2.06},   // 3: a block's rows wrap onto the base's neighbours
    {32, 0.6, 0.3, 2.06},    // 2: every stencil wraps onto itself
};

TEST(ColouredCellsAgainstOracle, OneStepMatchesAtRelative1e12OnOddEvenAndTinyGrids) {
  constexpr double kRel = 1e-12;
  std::set<int> sizes;
  for (const ContactModel model : {ContactModel::series, ContactModel::parallel}) {
    for (const BoxCase& c : kOracleCases) {
      Prepared p = sheared_box(c.particles, c.phi, 0.05, c.skin, c.r0, model);
      sizes.insert(coloured_cells_per_side(p.setup.box.side, c.r0 + c.skin));
      expect_fractional_offset(p.setup, c, p.state.step);
      // A few oracle steps, so that contacts carry history into the comparison.
      {
        auto oracle = make_kernel("oracle", p.setup);
        oracle->load(p.state);
        for (int s = 0; s < 20; ++s) oracle->step(false);
        oracle->save(p.state);
      }
      ASSERT_GT(p.state.contacts.size(), 0u);
      for (int threads = 1; threads <= 2; ++threads) {
        SCOPED_TRACE(std::string(to_string(model)) + ", " + describe(c, p.setup) + ", " + std::to_string(threads) +
                     " threads");
        KernelSetup setup = p.setup;
        setup.threads = threads;
        auto oracle = make_kernel("oracle", p.setup);
        auto kernel = make_kernel("cells-coloured", setup);
        oracle->load(p.state);
        kernel->load(p.state);
        SystemState round_trip;
        kernel->save(round_trip);
        EXPECT_EQ(round_trip.position, p.state.position);
        EXPECT_EQ(round_trip.velocity, p.state.velocity);
        EXPECT_EQ(round_trip.contacts, p.state.contacts);

        const StepSample so = oracle->step(true);
        const StepSample sk = kernel->step(true);
        SystemState o1, k1;
        oracle->save(o1);
        kernel->save(k1);
        const double offset = setup.box.offset(o1.step, setup.dt);
        EXPECT_EQ(k1.step, o1.step);
        // The loaded net forces are summed as the oracle sums them, so the
        // first step's positions are bitwise the oracle's.
        EXPECT_EQ(k1.position, o1.position);
        EXPECT_LE(normwise_difference(o1.velocity, k1.velocity), kRel);
        EXPECT_TRUE(contacts_match(o1, k1, kRel));
        EXPECT_EQ(sk.contacts, so.contacts);
        EXPECT_LE(matrix_difference(so.contact_virial, sk.contact_virial), kRel);
        EXPECT_LE(matrix_difference(so.kinetic, sk.kinetic), kRel);
        EXPECT_EQ(sk.profile_count, so.profile_count);

        oracle->step(false);
        kernel->step(false);
        SystemState o2, k2;
        oracle->save(o2);
        kernel->save(k2);
        EXPECT_LE(position_difference(setup.box, offset, o2, k2), kRel);
        EXPECT_LE(normwise_difference(kicks(setup.box, o1, o2), kicks(setup.box, k1, k2)), kRel);
        EXPECT_TRUE(contacts_match(o2, k2, kRel));
      }
    }
  }
  EXPECT_TRUE(sizes.contains(2) && sizes.contains(3)) << "tiny grids should be covered";
  EXPECT_TRUE(std::any_of(sizes.begin(), sizes.end(), [](int n) { return n > 3 && n % 2 == 1; }));
  EXPECT_TRUE(std::any_of(sizes.begin(), sizes.end(), [](int n) { return n > 3 && n % 2 == 0; }));
}

// Trajectories diverge chaotically from round-off (here only the order of the
// net-force sums differs), so the tolerance grows by a decade per 200 steps
// from 1e-12, as in kernel_crosscheck_test.cpp. Observed: at most 5e-14 (contact
// forces) after 300 steps.
double growing_tolerance(int steps) { return 1e-12 * std::pow(10.0, steps / 200.0); }

TEST(ColouredCellsAgainstOracle, ShortShearedTrajectoryFollowsTheOracleWithinAGrowingTolerance) {
  constexpr int kSteps = 300, kEvery = 25;
  struct Checkpoint {
    SystemState state;
    StepSample sample;
  };
  for (const BoxCase& c : {kOracleCases[0], kOracleCases[2], kOracleCases[3]}) {
    const Prepared p = sheared_box(c.particles, c.phi, 0.05, c.skin, c.r0);
    // The oracle's trajectory first, then each thread count's: a threaded
    // kernel's idle threads would otherwise spin beside the serial oracle.
    std::vector<Checkpoint> reference;
    {
      auto oracle = make_kernel("oracle", p.setup);
      oracle->load(p.state);
      for (int s = 1; s <= kSteps; ++s) {
        const StepSample sample = oracle->step(s % kEvery == 0);
        if (s % kEvery != 0) continue;
        Checkpoint point{{}, sample};
        oracle->save(point.state);
        reference.push_back(std::move(point));
      }
    }
    for (int threads = 1; threads <= 2; ++threads) {
      SCOPED_TRACE(describe(c, p.setup) + ", " + std::to_string(threads) + " threads");
      KernelSetup setup = p.setup;
      setup.threads = threads;
      auto kernel = make_kernel("cells-coloured", setup);
      kernel->load(p.state);
      for (int s = 1; s <= kSteps; ++s) {
        const StepSample sk = kernel->step(s % kEvery == 0);
        if (s % kEvery != 0) continue;
        SCOPED_TRACE("step " + std::to_string(s));
        const Checkpoint& o = reference[static_cast<std::size_t>(s / kEvery - 1)];
        const double tolerance = growing_tolerance(s);
        SystemState k;
        kernel->save(k);
        const double offset = setup.box.offset(o.state.step, setup.dt);
        EXPECT_LE(position_difference(setup.box, offset, o.state, k), tolerance);
        EXPECT_LE(normwise_difference(peculiar_velocities(setup.box, o.state), peculiar_velocities(setup.box, k)),
                  tolerance);
        EXPECT_TRUE(contacts_match(o.state, k, tolerance));
        EXPECT_LE(matrix_difference(o.sample.contact_virial, sk.contact_virial), tolerance);
        EXPECT_LE(matrix_difference(o.sample.kinetic, sk.kinetic), tolerance);
        if (::testing::Test::HasFailure()) return;
      }
      EXPECT_GT(kernel->counters().rebuilds, 2u);
    }
  }
}

// cells-coloured keeps its per-unit pair lists from one rebuild to the next
// while the shear strain grows (the staleness decision measures displacements
// relative to the mean flow), so the image above travels more than a cell
// width between rebuilds and the cell adjacency across the z boundary changes
// under the lists. Here the offset also passes L (and restarts at 0) some 50
// steps after a rebuild: pairs across the boundary must still be found, with
// the oracle's forces, until the next rebuild and after it. Small velocity
// fluctuations make the rebuilds rare. Tested to fail: lists cut at r0 + skin/2
// instead of r0 + skin, and (before the lists) a stencil taken at the current
// offset or an image shift reduced mod L.
TEST(ColouredCellsAgainstOracle, PairsAcrossTheShearedBoundarySurviveTheOffsetWrappingBetweenRebuilds) {
  // 17 cells per side: the image can travel up to 2.5 cell widths between
  // rebuilds (a strain of skin / r0), more than a misplaced stencil absorbs.
  const BoxCase c{8000, 0.5, 0.3, 2.06};
  Prepared p = sheared_box(c.particles, c.phi, 0.05, c.skin, c.r0);
  const LeesEdwardsBox& box = p.setup.box;
  const double dt = p.setup.dt;
  for (std::size_t k = 0; k < p.state.size(); ++k) {
    Vec3& v = p.state.velocity[k];
    const double affine = box.shear_rate * p.state.position[k].z();
    v = 0.02 * v;
    v.x() += 0.98 * affine;
  }
  // The first step from which the offset wraps within 40 to 60 steps.
  std::uint64_t start = p.state.step;
  while (!(box.offset(start + 60, dt) < box.offset(start + 40, dt))) ++start;
  p.state.step = start;
  {
    auto oracle = make_kernel("oracle", p.setup);  // contacts with history
    oracle->load(p.state);
    for (int s = 0; s < 3; ++s) oracle->step(false);
    oracle->save(p.state);
  }
  constexpr int kSteps = 250;
  // The kernel's positions are unwrapped by up to a few a beyond L, the
  // oracle's wrapped: separations differ by rounding of order ulp(L) ~ 1e-14,
  // which the slow, barely compressed contacts here (f ~ 1e-2) carry into f at
  // about 2e-12 relative within 60 steps. A missed pair fails the pair match
  // exactly, and a pair seen through a wrong image would be off by O(1).
  constexpr double kRel = 1e-9;
  for (int threads = 1; threads <= 2; ++threads) {
    SCOPED_TRACE(describe(c, p.setup) + ", " + std::to_string(threads) + " threads");
    KernelSetup setup = p.setup;
    setup.threads = threads;
    auto oracle = make_kernel("oracle", p.setup);
    auto kernel = make_kernel("cells-coloured", setup);
    oracle->load(p.state);
    kernel->load(p.state);
    bool wrapped_between_rebuilds = false;
    std::size_t across_after_wrap = 0;
    double image_travel = 0.0;  // of the image above, from load() to the first rebuild
    for (int s = 1; s <= kSteps; ++s) {
      const std::uint64_t rebuilds_before = kernel->counters().rebuilds;
      oracle->step(false);
      kernel->step(false);
      SystemState o, k;
      oracle->save(o);
      kernel->save(k);
      SCOPED_TRACE("step " + std::to_string(s));
      ASSERT_TRUE(contacts_match(o, k, kRel));
      const bool wrap = box.offset(k.step, dt) < box.offset(k.step - 1, dt);
      if (wrap && kernel->counters().rebuilds == rebuilds_before && rebuilds_before == 1) {
        wrapped_between_rebuilds = true;  // the cells are still those of load()
      }
      if (kernel->counters().rebuilds == 1) image_travel = box.image_velocity() * s * dt;
      if (wrapped_between_rebuilds && kernel->counters().rebuilds == 1) {
        for (const ContactRecord& r : k.contacts) {
          across_after_wrap += std::fabs(k.position[r.i].z() - k.position[r.j].z()) > box.side / 2;
        }
      }
    }
    EXPECT_TRUE(wrapped_between_rebuilds) << "the offset should wrap before the first rebuild after load()";
    EXPECT_GT(across_after_wrap, 0u) << "contacts across the z boundary after the wrap, before the next rebuild";
    EXPECT_GE(kernel->counters().rebuilds, 2u) << "the run should also cross a rebuild";
    EXPECT_GT(image_travel, box.side / coloured_cells_per_side(box.side, c.r0 + c.skin))
        << "the image above should move by more than a cell width between rebuilds";
  }
}

// The benchmark-only race-avoidance variants (suite/bench/race_bench.cpp) on a
// small sheared box with history: every pair's f bitwise the reference's, net
// forces bitwise where the variant keeps the reference's order (owner ranges
// with deferred forces on 1 and 2 threads; atomics and per-thread buffers on
// 1) and within 1e-12 otherwise, no third law bitwise on 1 and 2 threads.
TEST(RaceVariants, EveryVariantAgreesWithTheSerialReference) {
  Prepared p = sheared_box(2000, 0.6, 0.05, 0.3, 2.06);
  {
    auto oracle = make_kernel("oracle", p.setup);
    oracle->load(p.state);
    for (int s = 0; s < 20; ++s) oracle->step(false);
    oracle->save(p.state);
  }
  const race_variants::ContactScene scene = race_variants::from_state(p.state, p.setup.box, p.setup.law, p.setup.dt,
                                                                      p.setup.law.contact_distance + p.setup.skin);
  ASSERT_GT(scene.contacts(), 1000u);
  // The two owner ranges must share pairs, or nothing is deferred or contended.
  const std::vector<std::size_t> bounds = race_variants::split_rows(scene.row_start, 2);
  std::size_t crossing = 0;
  for (std::size_t i = 0; i < bounds[1]; ++i) {
    for (std::uint32_t e = scene.row_start[i]; e < scene.row_start[i + 1]; ++e)
      crossing += scene.partner[e] >= bounds[1];
  }
  EXPECT_GT(crossing, 10u);
  const std::vector<race_variants::Check> checks = race_variants::check_variants(scene);
  EXPECT_EQ(checks.size(), 2 * std::size(race_variants::kVariants));
  for (const race_variants::Check& c : checks) {
    SCOPED_TRACE(std::string(c.variant) + " on " + std::to_string(c.threads) + " threads");
    EXPECT_TRUE(c.pair_forces_bitwise);
    EXPECT_LE(c.net_force_difference, 1e-12);
    EXPECT_TRUE(c.passed) << "net forces bitwise: " << c.net_forces_bitwise
                          << ", same on 1 and 2 threads: " << c.same_as_other_thread_count;
  }
}

// A negative control for the check above: a deliberately racy accumulation,
// the lost update of an unsynchronised +=. Each thread sums its rows' pair
// forces (both ends) into its own copy and then stores, not adds, that copy
// into the net forces of every particle it touched, in thread order, as two
// threads that read a particle's force before either wrote it back would. On
// one thread that is the reference's order exactly; on two, a particle with
// pairs in both ranges keeps only the last thread's part.
void lost_update(const race_variants::ContactScene& scene, race_variants::Workspace& w,
                 race_variants::PassResult& out) {
  const race_variants::PairForce pair(scene);
  const std::size_t n = scene.particles();
  const std::vector<std::size_t> bounds = race_variants::split_rows(scene.row_start, w.threads);
  std::vector<std::vector<Vec3>> partial(static_cast<std::size_t>(w.threads), std::vector<Vec3>(n, Vec3::Zero()));
  std::vector<std::vector<bool>> touched(static_cast<std::size_t>(w.threads), std::vector<bool>(n, false));
  for (std::size_t t = 0; t < static_cast<std::size_t>(w.threads); ++t) {
    for (std::size_t i = bounds[t + 1]; i-- > bounds[t];) {
      for (std::uint32_t e = scene.row_start[i + 1]; e-- > scene.row_start[i];) {
        const std::uint32_t j = scene.partner[e];
        const Vec3 p = pair(static_cast<std::uint32_t>(i), j, scene.history[e], out.force[e]);
        partial[t][i] -= p;
        partial[t][j] += p;
        touched[t][i] = touched[t][j] = true;
      }
    }
  }
  for (std::size_t k = 0; k < n; ++k) out.fx[k] = out.fy[k] = out.fz[k] = 0.0;
  for (std::size_t t = 0; t < static_cast<std::size_t>(w.threads); ++t) {
    for (std::size_t k = 0; k < n; ++k) {
      if (!touched[t][k]) continue;
      out.fx[k] = partial[t][k].x();
      out.fy[k] = partial[t][k].y();
      out.fz[k] = partial[t][k].z();
    }
  }
}

TEST(RaceVariants, NegativeControlALostUpdateOnTwoThreadsFailsTheCheck) {
  Prepared p = sheared_box(2000, 0.6, 0.05, 0.3, 2.06);
  {
    auto oracle = make_kernel("oracle", p.setup);
    oracle->load(p.state);
    for (int s = 0; s < 20; ++s) oracle->step(false);
    oracle->save(p.state);
  }
  const race_variants::ContactScene scene = race_variants::from_state(p.state, p.setup.box, p.setup.law, p.setup.dt,
                                                                      p.setup.law.contact_distance + p.setup.skin);
  const race_variants::Variant racy[] = {{"lost_update", lost_update, true, true}};
  const std::vector<race_variants::Check> checks = race_variants::check_variants(scene, racy);
  ASSERT_EQ(checks.size(), 2u);
  EXPECT_TRUE(checks[0].passed) << "one thread has nothing to race with";
  EXPECT_FALSE(checks[1].passed) << "the check did not see the lost updates on 2 threads";
  EXPECT_GT(checks[1].net_force_difference, 1e-6);
}

}  // namespace
}  // namespace shearbench
