// shearbench-lammps as a program: what it refuses and why, and that splitting a
// run into several `run` commands leaves the series history intact.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <shearbench/formats/lammps_export.hpp>

#include "lammps/lammps_support.hpp"

namespace shearbench {
namespace {

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_text(const std::filesystem::path& file, const std::string& text) { std::ofstream(file) << text; }

ShearScene small_scene() {
  ShearScene scene;
  scene.particles = 108;
  scene.volume_fraction = 0.55;
  scene.law = {1.0, 1.0 / 0.3, 2.0};
  scene.shear_rate = 0.1;
  scene.dt = 0.02;
  scene.steps = 200;
  scene.seed = 2;
  scene.packing_sweeps = 100;
  return scene;
}

// The exported deck with its final `run ${steps}` replaced by `replacement`.
std::filesystem::path exported_deck(const std::string& name, const std::string& replacement) {
  const auto folder = lammps_test::work_folder(name);
  export_lammps(validate(small_scene()), folder);
  std::string deck = read_text(folder / lammps_deck_name);
  const std::string run = "run             ${steps}\n";
  const auto at = deck.rfind(run);
  EXPECT_NE(at, std::string::npos);
  deck.replace(at, run.size(), replacement);
  write_text(folder / lammps_deck_name, deck);
  return folder;
}

TEST(LammpsDriver, RunsTheExportedDeckAndNamesItsStyles) {
  const auto folder = exported_deck("plain", "run ${steps}\n");
  ASSERT_EQ(lammps_test::run_driver(folder, "-in scene.in -log log.txt -var steps 20"), 0)
      << lammps_test::tail(folder / "screen.txt");
  const std::string log = read_text(folder / "log.txt");
  EXPECT_NE(log.find("added pair style gran/series"), std::string::npos);
  EXPECT_NE(log.find("gran/series: series model"), std::string::npos);
  EXPECT_NE(log.find("steps with 108 atoms"), std::string::npos);
}

TEST(LammpsDriver, RefusesADeckThatUsesClear) {
  const auto folder = exported_deck("clear", "run 10\nclear\n");
  EXPECT_EQ(lammps_test::run_driver(folder, "-in scene.in -log none"), 2);
  const std::string screen = read_text(folder / "screen.txt");
  EXPECT_NE(screen.find("uses `clear`"), std::string::npos) << screen;
}

TEST(LammpsDriver, RefusesToWriteARestartFile) {
  const auto folder = exported_deck("restart", "run 10\nwrite_restart state.restart\n");
  EXPECT_NE(lammps_test::run_driver(folder, "-in scene.in -log none"), 0);
  const std::string screen = read_text(folder / "screen.txt");
  EXPECT_NE(screen.find("does not support restart files"), std::string::npos) << screen;
}

TEST(LammpsDriver, RefusesNewtonOnAndNamesTheFix) {
  const auto folder = exported_deck("newton", "run ${steps}\n");
  std::string deck = read_text(folder / lammps_deck_name);
  deck.replace(deck.find("newton          off"), 19, "newton          on ");
  write_text(folder / lammps_deck_name, deck);
  EXPECT_NE(lammps_test::run_driver(folder, "-in scene.in -log none"), 0);
  const std::string screen = read_text(folder / "screen.txt");
  EXPECT_NE(screen.find("needs 'newton off'"), std::string::npos) << screen;
}

TEST(LammpsDriver, RefusesAnUnknownPairVariant) {
  const auto folder = exported_deck("bad_pair", "run ${steps}\n");
  EXPECT_EQ(lammps_test::run_driver(folder, "-in scene.in -log none -var pair kelvin"), 2);
  EXPECT_NE(read_text(folder / "screen.txt").find("pair = kelvin is not one of"), std::string::npos);
}

TEST(LammpsDriver, SplittingARunInTheMiddleOfAContactKeepsItsHistory) {
  // Each `run` recomputes the forces of its first step in setup(): from the
  // stored history, not by advancing it again. The collision deck split at step
  // 60, inside the contact (steps 1 to about 130), against one run.
  const std::string deck = read_text(SHEARBENCH_LAMMPS_EXAMPLES "/collision.in");
  const std::string run = "run             ${steps}\n";
  ASSERT_NE(deck.rfind(run), std::string::npos);
  std::filesystem::path folders[2] = {lammps_test::work_folder("one_run"), lammps_test::work_folder("two_runs")};
  for (int k = 0; k < 2; ++k) {
    std::string text = deck;
    text.replace(text.rfind(run), run.size(), k == 0 ? "run 200\n" : "run 60\nrun 140\n");
    write_text(folders[k] / "collision.in", text);
    ASSERT_EQ(lammps_test::run_driver(folders[k], "-in collision.in -log none -var ratio 0.3"), 0)
        << lammps_test::tail(folders[k] / "screen.txt");
  }
  const auto a = lammps_test::read_dump(folders[0] / "collision.dump");
  auto b = lammps_test::read_dump(folders[1] / "collision.dump");
  // The second run dumps step 60 again.
  b.erase(std::unique(b.begin(), b.end(), [](const auto& x, const auto& y) { return x.step == y.step; }), b.end());
  ASSERT_EQ(a.size(), 201u);
  ASSERT_EQ(b.size(), 201u);
  EXPECT_NE(a[60].atoms[0].force.norm(), 0.0) << "step 60 should be inside the contact";
  for (std::size_t n = 0; n < a.size(); ++n) {
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(a[n].atoms[i].position, b[n].atoms[i].position) << "step " << n;
      EXPECT_EQ(a[n].atoms[i].velocity, b[n].atoms[i].velocity) << "step " << n;
      EXPECT_EQ(a[n].atoms[i].force, b[n].atoms[i].force) << "step " << n;
    }
  }
}

// Largest position or velocity difference over the common dumped steps.
double largest_difference(const std::vector<lammps_test::DumpFrame>& a, std::vector<lammps_test::DumpFrame> b) {
  b.erase(std::unique(b.begin(), b.end(), [](const auto& x, const auto& y) { return x.step == y.step; }), b.end());
  EXPECT_EQ(a.size(), b.size());
  double largest = 0.0;
  for (std::size_t n = 0; n < std::min(a.size(), b.size()); ++n) {
    EXPECT_EQ(a[n].step, b[n].step);
    for (std::size_t i = 0; i < a[n].atoms.size(); ++i) {
      largest = std::max({largest, (a[n].atoms[i].position - b[n].atoms[i].position).norm(),
                          (a[n].atoms[i].velocity - b[n].atoms[i].velocity).norm()});
    }
  }
  return largest;
}

TEST(LammpsDriver, SplittingAShearRunKeepsTheTrajectoryWithDeformStepAhead) {
  // At the setup of each run LAMMPS remaps atoms across the sheared boundary with
  // the box of the next step; fix deform/step-ahead puts the box back for the
  // setup. Three runs against one, and the control without the fix.
  const auto one = exported_deck("shear_one_run", "run 150\n");
  const auto three = exported_deck("shear_three_runs", "run 50\nrun 30\nrun 70\n");
  const auto unfixed = exported_deck("shear_three_runs_unfixed", "run 50\nrun 30\nrun 70\n");
  std::string deck = read_text(unfixed / lammps_deck_name);
  const std::string fix_line = "fix             step_ahead all deform/step-ahead";
  ASSERT_NE(deck.find(fix_line), std::string::npos);
  deck.replace(deck.find(fix_line), fix_line.size(), "# (fix deform/step-ahead left out)");
  write_text(unfixed / lammps_deck_name, deck);
  for (const auto& folder : {one, three, unfixed}) {
    ASSERT_EQ(lammps_test::run_driver(folder, "-in scene.in -log none -var dump_every 1"), 0)
        << lammps_test::tail(folder / "screen.txt");
  }
  const auto reference = lammps_test::read_dump(one / "dump.txt");
  ASSERT_EQ(reference.size(), 151u);
  const double with_fix = largest_difference(reference, lammps_test::read_dump(three / "dump.txt"));
  const double without_fix = largest_difference(reference, lammps_test::read_dump(unfixed / "dump.txt"));
  EXPECT_LT(with_fix, 1e-12);
  EXPECT_GT(without_fix, 1e-8);
  std::printf("three runs against one: %.3g with deform/step-ahead, %.3g without\n", with_fix, without_fix);
}

}  // namespace
}  // namespace shearbench
