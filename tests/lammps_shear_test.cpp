// shearbench-lammps on scenes written by export-lammps, step by step against this
// suite's oracle (the first step included): the series style on 1 and 2 ranks,
// through atom sorting, migrations and a flip of the triclinic box; the history
// control that drops records at migration; the parallel model, in gran/series
// and in LAMMPS's own gran/hooke.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <shearbench/physics/pair_geometry.hpp>
#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/formats/lammps_export.hpp>

#include "lammps/lammps_support.hpp"

namespace shearbench {
namespace {

using lammps_test::DumpFrame;

// Dense and strongly sheared so that contacts form from the first steps; 300
// steps reach a strain of 0.6, past the tilt flip at 0.5 (where every atom is
// remapped and many migrate: in the tilted box the affine flow alone does not
// move atoms between ranks).
ShearScene test_scene(ContactModel model, double ratio) {
  ShearScene scene;
  scene.particles = 256;
  scene.volume_fraction = 0.6;
  scene.model = model;
  scene.law = ContactLaw::from_ratio(1.0, ratio, scene.mass, 2.0);
  scene.shear_rate = 0.1;
  scene.dt = 0.02;
  scene.steps = 300;
  scene.sample_every = 10;
  scene.seed = 5;
  scene.packing_sweeps = 200;
  return scene;
}

// States after steps 0..scene.steps of the oracle.
std::vector<SystemState> oracle_trajectory(const ShearScene& scene) {
  auto kernel = make_kernel("oracle", scene.kernel_setup());
  SystemState state = initial_shear_state(validate(scene));
  kernel->load(state);
  std::vector<SystemState> states{state};
  for (std::uint64_t n = 0; n < scene.steps; ++n) {
    kernel->step(false);
    kernel->save(state);
    states.push_back(state);
  }
  return states;
}

struct Difference {
  double position = 0.0;  // largest |x_suite - x_lammps| over atoms (minimum image)
  double velocity = 0.0;  // largest |v_suite - v_lammps| at the half step t - dt/2
};

// LAMMPS's frame in the suite's terms: positions wrapped into [0, L)^3 with the
// Lees-Edwards offset of the step, velocities taken back to the half step.
Difference compare(const ShearScene& scene, const DumpFrame& frame, const SystemState& state) {
  const KernelSetup setup = scene.kernel_setup();
  const double offset = setup.box.offset(frame.step, scene.dt);
  Difference difference;
  for (std::size_t i = 0; i < state.size(); ++i) {
    Vec3 x = frame.atoms[i].position;
    Vec3 v = frame.atoms[i].velocity - (0.5 * scene.dt / scene.mass) * frame.atoms[i].force;
    wrap_into_box(setup.box, offset, x, v);
    const Separation sep = minimum_image(setup.box, offset, state.position[i] - x);
    Vec3 dv = state.velocity[i] - v;
    dv.x() -= sep.image_z * setup.box.image_velocity();
    difference.position = std::max(difference.position, sep.vector.norm());
    difference.velocity = std::max(difference.velocity, dv.norm());
  }
  return difference;
}

struct LammpsRun {
  std::filesystem::path folder;
  std::vector<DumpFrame> frames;
  std::map<std::string, double> thermo;  // last thermo row
};

LammpsRun run_scene(const ShearScene& scene, const std::string& name, const std::string& pair, int ranks,
                    const std::string& extra = "") {
  LammpsRun run;
  run.folder = lammps_test::work_folder(name);
  export_lammps(validate(scene), run.folder);
  std::string arguments = fmt::format("-in {} -log log.txt -var pair {} -var dump_every 1 -var sort_every 20 {}",
                                      lammps_deck_name, pair, extra);
  if (ranks == 2) arguments += " -var px 2 -var py 1 -var pz 1";
  const int status = lammps_test::run_driver(run.folder, arguments, ranks);
  EXPECT_EQ(status, 0) << lammps_test::tail(run.folder / "screen.txt");
  if (status == 0) {
    run.frames = lammps_test::read_dump(run.folder / "dump.txt");
    run.thermo = lammps_test::last_thermo(run.folder / "log.txt");
    // The exported deck dumps the radius with the particles (OVITO reads it).
    std::size_t wrong_radius = 0;
    for (const auto& frame : run.frames) {
      for (const auto& atom : frame.atoms) wrong_radius += atom.radius != scene.radius;
    }
    EXPECT_EQ(wrong_radius, 0u) << "atom rows whose dumped radius is not the scene's " << scene.radius;
  }
  return run;
}

// Largest difference from the oracle over all steps, and the first step at which
// it exceeds `tolerance` (frames.size() if never).
struct Divergence {
  Difference largest;
  std::size_t first_step_over = 0;
};

Divergence divergence(const ShearScene& scene, const LammpsRun& run, const std::vector<SystemState>& states,
                      double tolerance) {
  Divergence result;
  result.first_step_over = run.frames.size();
  for (std::size_t n = 0; n < run.frames.size(); ++n) {
    EXPECT_EQ(run.frames[n].step, n);
    const Difference d = compare(scene, run.frames[n], states[n]);
    result.largest.position = std::max(result.largest.position, d.position);
    result.largest.velocity = std::max(result.largest.velocity, d.velocity);
    if (result.first_step_over == run.frames.size() && std::max(d.position, d.velocity) > tolerance) {
      result.first_step_over = n;
    }
  }
  return result;
}

bool tilt_flipped(const LammpsRun& run) {
  for (std::size_t n = 1; n < run.frames.size(); ++n) {
    if (run.frames[n].tilt_xz < run.frames[n - 1].tilt_xz) return true;
  }
  return false;
}

// Round-off grows slowly through the contacts: measured below 1e-13 over these 300 steps.
constexpr double kRoundOff = 1e-11;

// Every record of the contacts file against the oracle's contact list at that
// step: the same pairs, both records of each pair, f_ij = f_ji = f_oracle.
// Returns the number of records checked; `split` counts pairs whose atoms were
// on different ranks.
std::size_t check_contacts(const LammpsRun& run, const std::vector<SystemState>& states, std::size_t& split) {
  const auto contacts = lammps_test::read_contacts(run.folder / "contacts.txt");
  std::size_t records = 0;
  split = 0;
  for (std::size_t n = 1; n < states.size(); ++n) {
    const auto found = contacts.find(n);
    const std::size_t stored = found == contacts.end() ? 0 : found->second.size();
    EXPECT_EQ(stored, 2 * states[n].contacts.size()) << "step " << n;
    if (found == contacts.end()) continue;
    double largest_force_difference = 0.0, largest_asymmetry = 0.0;
    for (const ContactRecord& c : states[n].contacts) {
      const auto ij = found->second.find({c.i + 1, c.j + 1});
      const auto ji = found->second.find({c.j + 1, c.i + 1});
      if (ij == found->second.end() || ji == found->second.end()) {
        ADD_FAILURE() << "step " << n << ": LAMMPS lacks a record of contact " << c.i + 1 << "-" << c.j + 1;
        continue;
      }
      largest_force_difference =
          std::max({largest_force_difference, std::fabs(ij->second - c.force), std::fabs(ji->second - c.force)});
      largest_asymmetry = std::max(largest_asymmetry, std::fabs(ij->second - ji->second));
      if (run.frames[n].atoms[c.i].rank != run.frames[n].atoms[c.j].rank) ++split;
      records += 2;
    }
    EXPECT_LT(largest_force_difference, kRoundOff) << "step " << n;
    EXPECT_LT(largest_asymmetry, 1e-14) << "step " << n;
  }
  return records;
}

TEST(LammpsShear, SeriesStyleFollowsTheOracleEveryStepThroughSortingAndATiltFlip) {
  const ShearScene scene = test_scene(ContactModel::series, 0.3);
  const auto states = oracle_trajectory(scene);
  const LammpsRun run = run_scene(scene, "series_1rank", "series", 1, "-var contacts_file contacts.txt");
  ASSERT_EQ(run.frames.size(), states.size());
  const Divergence d = divergence(scene, run, states, kRoundOff);
  EXPECT_EQ(d.first_step_over, run.frames.size())
      << fmt::format("largest differences: position {:.3g}, velocity {:.3g}", d.largest.position, d.largest.velocity);
  EXPECT_TRUE(tilt_flipped(run));
  EXPECT_GT(run.thermo.at("f_SHEARBENCH_CONTACT_HISTORY[2]"), 0.0) << "no history record was moved by sorting";
  std::size_t split = 0;
  EXPECT_GT(check_contacts(run, states, split), 10000u);
  std::printf(
      "1 rank vs oracle, 300 steps: largest position difference %.3g, velocity %.3g; "
      "records moved by sorting %g\n",
      d.largest.position, d.largest.velocity, run.thermo.at("f_SHEARBENCH_CONTACT_HISTORY[2]"));
}

TEST(LammpsShear, SeriesStyleOnTwoRanksFollowsTheOracleThroughMigrations) {
  const ShearScene scene = test_scene(ContactModel::series, 0.3);
  const auto states = oracle_trajectory(scene);
  const LammpsRun run = run_scene(scene, "series_2ranks", "series", 2, "-var contacts_file contacts.txt");
  ASSERT_EQ(run.frames.size(), states.size());
  const Divergence d = divergence(scene, run, states, kRoundOff);
  EXPECT_EQ(d.first_step_over, run.frames.size())
      << fmt::format("largest differences: position {:.3g}, velocity {:.3g}", d.largest.position, d.largest.velocity);
  const double migrated = run.thermo.at("f_SHEARBENCH_CONTACT_HISTORY[1]");
  EXPECT_GT(migrated, 100.0) << "too few history records migrated with their atoms for the test to mean much";
  std::size_t split = 0;
  EXPECT_GT(check_contacts(run, states, split), 10000u);
  EXPECT_GT(split, 1000u) << "too few contacts had their two atoms on different ranks";
  std::printf(
      "2 ranks vs oracle: largest position difference %.3g, velocity %.3g; %g records migrated, "
      "%zu contact-steps split across ranks\n",
      d.largest.position, d.largest.velocity, migrated, split);
}

TEST(LammpsShear, DroppingTheHistoryAtMigrationIsDetected) {
  // The control for the test above: the same run with migrating atoms forgetting
  // their records must leave the oracle's trajectory, and only once atoms with
  // contacts migrate.
  const ShearScene scene = test_scene(ContactModel::series, 0.3);
  const auto states = oracle_trajectory(scene);
  const LammpsRun kept = run_scene(scene, "series_2ranks_kept", "series", 2);
  const LammpsRun dropped = run_scene(scene, "series_2ranks_dropped", "series", 2, "-var history_exchange drop");
  ASSERT_EQ(dropped.frames.size(), states.size());
  const Divergence d = divergence(scene, dropped, states, kRoundOff);
  EXPECT_LT(d.first_step_over, dropped.frames.size()) << "losing the history at migration went unnoticed";
  EXPECT_GT(std::max(d.largest.position, d.largest.velocity), 1e-6);
  // Before the first migration of a record the two runs are the same run.
  std::size_t first_migration = kept.frames.size();
  for (std::size_t n = 1; n < kept.frames.size(); ++n) {
    for (std::size_t i = 0; i < kept.frames[n].atoms.size(); ++i) {
      if (kept.frames[n].atoms[i].rank != kept.frames[n - 1].atoms[i].rank) {
        first_migration = std::min(first_migration, n);
      }
    }
  }
  EXPECT_GE(d.first_step_over, first_migration);
  std::printf(
      "history dropped at migration: first atom migration at step %zu, trajectory leaves the oracle at "
      "step %zu, largest differences: position %.3g, velocity %.3g\n",
      first_migration, d.first_step_over, d.largest.position, d.largest.velocity);
}

TEST(LammpsShear, ParallelModelOfTheStyleFollowsTheOracle) {
  const ShearScene scene = test_scene(ContactModel::parallel, 2.0);
  const auto states = oracle_trajectory(scene);
  const LammpsRun run = run_scene(scene, "parallel_1rank", "parallel", 1);
  ASSERT_EQ(run.frames.size(), states.size());
  const Divergence d = divergence(scene, run, states, kRoundOff);
  EXPECT_EQ(d.first_step_over, run.frames.size())
      << fmt::format("largest differences: position {:.3g}, velocity {:.3g}", d.largest.position, d.largest.velocity);
  EXPECT_GT(states.back().contacts.size(), 100u);
}

// LAMMPS's gran/hooke with normal terms only is f = K (r0 - r) + R v_n with the
// instantaneous approach rate v_n = -(v_j - v_i) . n of the half-step velocities at
// the new positions; the suite's parallel model uses the closing distance over the
// step, s / dt = v_n + dt |u_t|^2 / (2 r) + O(dt^2) (u_t the tangential relative
// velocity). Per step, on LAMMPS's own states: its forces are the first law to
// round-off, and the two laws differ by that term.
struct LawCheck {
  double hooke_force_error = 0.0;    // largest |F_lammps - F_hooke law| per atom
  double term_relative_error = 0.0;  // largest |(f_suite - f_hooke) / (R dt |u_t|^2 / 2r) - 1| per contact
  std::size_t contacts = 0;
};

LawCheck check_hooke_law(const ShearScene& scene, const DumpFrame& frame) {
  const KernelSetup setup = scene.kernel_setup();
  const double offset = setup.box.offset(frame.step, scene.dt);
  const double r0 = scene.law.contact_distance, stiffness = scene.law.stiffness, dashpot = scene.law.dashpot;
  const std::size_t n = frame.atoms.size();
  std::vector<Vec3> x(n), v(n), hooke(n, Vec3::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = frame.atoms[i].position;
    v[i] = frame.atoms[i].velocity - (0.5 * scene.dt / scene.mass) * frame.atoms[i].force;
    wrap_into_box(setup.box, offset, x[i], v[i]);
  }
  LawCheck check;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const Separation sep = minimum_image(setup.box, offset, x[j] - x[i]);
      const double r = sep.vector.norm();
      if (r >= r0) continue;
      const Vec3 normal = sep.vector / r;
      const Vec3 dv = image_relative_velocity(setup.box, v[i], v[j], sep.image_z);
      const double approach_rate = -dv.dot(normal);
      const double f_hooke = stiffness * (r0 - r) + dashpot * approach_rate;
      const double f_suite =
          stiffness * (r0 - r) + dashpot * approach_increment(sep.vector, r, dv, scene.dt) / scene.dt;
      const double tangential_squared = dv.squaredNorm() - approach_rate * approach_rate;
      const double term = dashpot * scene.dt * tangential_squared / (2.0 * r);
      if (term > 1e-9) {
        check.term_relative_error = std::max(check.term_relative_error, std::fabs((f_suite - f_hooke) / term - 1.0));
      }
      hooke[i] -= f_hooke * normal;
      hooke[j] += f_hooke * normal;
      ++check.contacts;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    check.hooke_force_error = std::max(check.hooke_force_error, (frame.atoms[i].force - hooke[i]).norm());
  }
  return check;
}

TEST(LammpsShear, HookeIsTheParallelModelWithTheInstantaneousApproachRate) {
  // Every step, the first included, of gran/hooke on the exported scene.
  const ShearScene scene = test_scene(ContactModel::parallel, 2.0);
  const LammpsRun run = run_scene(scene, "hooke_law", "hooke", 1);
  ASSERT_EQ(run.frames.size(), scene.steps + 1);
  std::size_t contact_steps = 0;
  double worst_force = 0.0, worst_term = 0.0;
  for (const DumpFrame& frame : run.frames) {
    const LawCheck check = check_hooke_law(scene, frame);
    EXPECT_LT(check.hooke_force_error, 1e-12) << "step " << frame.step;
    // Measured: 5.4e-3 at worst over 91213 contact-steps (the expansion's next
    // order in dt); 1.5e-2 is under three times that, so a law that drops or
    // doubles a part of the tangential term fails.
    EXPECT_LT(check.term_relative_error, 1.5e-2) << "step " << frame.step;
    contact_steps += check.contacts;
    worst_force = std::max(worst_force, check.hooke_force_error);
    worst_term = std::max(worst_term, check.term_relative_error);
  }
  EXPECT_GT(contact_steps, 10000u);
  std::printf(
      "gran/hooke = K delta + R v_n to %.3g per atom over %zu contact-steps; the suite's law differs by "
      "R dt |u_t|^2 / 2r to within %.3g relative\n",
      worst_force, contact_steps, worst_term);
}

// Largest trajectory difference from the oracle up to time `horizon`.
Difference difference_until(const ShearScene& scene, const LammpsRun& run, const std::vector<SystemState>& states,
                            double horizon) {
  Difference largest;
  for (std::size_t n = 0; n < run.frames.size() && static_cast<double>(n) * scene.dt <= horizon + 1e-9; ++n) {
    const Difference d = compare(scene, run.frames[n], states[n]);
    largest.position = std::max(largest.position, d.position);
    largest.velocity = std::max(largest.velocity, d.velocity);
  }
  return largest;
}

TEST(LammpsShear, HookeFollowsTheSuitesParallelModelToFirstOrderInDt) {
  // Over a short horizon the two trajectories differ by the O(dt) damping term
  // above: the difference halves with dt.
  constexpr double horizon = 1.0;  // T_n
  Difference at[2];
  for (int k = 0; k < 2; ++k) {
    ShearScene scene = test_scene(ContactModel::parallel, 2.0);
    scene.dt = k == 0 ? 0.02 : 0.01;
    scene.steps = static_cast<std::uint64_t>(std::llround(horizon / scene.dt));
    const auto states = oracle_trajectory(scene);
    const LammpsRun run = run_scene(scene, fmt::format("hooke_dt{}", k), "hooke", 1);
    ASSERT_EQ(run.frames.size(), states.size());
    at[k] = difference_until(scene, run, states, horizon);
    EXPECT_LT(at[k].position, 2e-3 * scene.dt);
    EXPECT_LT(at[k].velocity, 2e-3 * scene.dt);
  }
  const double position_order = std::log2(at[0].position / at[1].position);
  const double velocity_order = std::log2(at[0].velocity / at[1].velocity);
  EXPECT_NEAR(position_order, 1.0, 0.3);
  EXPECT_NEAR(velocity_order, 1.0, 0.3);
  std::printf(
      "gran/hooke vs the suite's parallel model over %g T_n: position %.3g (dt 0.02), %.3g (dt 0.01), "
      "order %.2f; velocity %.3g, %.3g, order %.2f\n",
      horizon, at[0].position, at[1].position, position_order, at[0].velocity, at[1].velocity, velocity_order);
}

TEST(LammpsShear, ADeckStartingAtTiltZeroLagsTheImagesByOneStep) {
  // Documents why the exported data file starts at tilt gamma L dt: fix deform
  // changes the box at the end of a step, so from tilt 0 the forces at step n
  // see the offset of step n - 1, and the trajectory leaves the suite's.
  const ShearScene scene = test_scene(ContactModel::series, 0.3);
  const auto states = oracle_trajectory(scene);
  const auto folder = lammps_test::work_folder("series_tilt_zero");
  export_lammps(validate(scene), folder);
  {
    std::ifstream in(folder / lammps_data_name);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string tilt_line = fmt::format("0 {} 0 xy xz yz", scene.shear_rate * scene.box_side() * scene.dt);
    const auto at = text.find(tilt_line);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, tilt_line.size(), "0 0 0 xy xz yz");
    std::ofstream(folder / lammps_data_name) << text;
  }
  ASSERT_EQ(lammps_test::run_driver(folder, "-in scene.in -log log.txt -var dump_every 1"), 0)
      << lammps_test::tail(folder / "screen.txt");
  LammpsRun run;
  run.folder = folder;
  run.frames = lammps_test::read_dump(folder / "dump.txt");
  const Divergence d = divergence(scene, run, states, kRoundOff);
  EXPECT_LT(d.first_step_over, run.frames.size());
  EXPECT_GT(d.largest.position, 1e-6);
  std::printf("deck from tilt 0: leaves the oracle at step %zu; largest differences position %.3g, velocity %.3g\n",
              d.first_step_over, d.largest.position, d.largest.velocity);
}

}  // namespace
}  // namespace shearbench
