// The bad-input and fault suite: each row is a command line, the exit status it
// must end with, a regular expression its message must match, and the file
// system of its working folder before and after (a refused or failed command
// writes nothing). Then focused checks of what good runs write where a run has
// no samples, a collision scene's result, a resume on another kernel and the
// build facts. Every run is tiny (N <= 500, a few hundred steps at most).

#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/run_command.hpp"
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

// A fresh folder per test, named uniquely so that concurrent test runs do not
// collide; removed at the end.
class Scratch {
 public:
  Scratch() {
    std::string pattern = (fs::temp_directory_path() / "shearbench-bad-input-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

using Outcome = shearbench::test::CommandOutcome;  // output: standard output and error together

// Runs shearbench with `arguments` in the folder `dir`.
Outcome run_in(const fs::path& dir, const std::string& arguments) {
  return shearbench::test::run_shell("cd '" + dir.string() + "' && " + SHEARBENCH_EXECUTABLE + " " + arguments +
                                     " 2>&1");
}

// Every path under dir with its size: what a command wrote shows as a change.
std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> entries;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    entries.insert(fs::relative(entry.path(), dir).string() + " " +
                   (entry.is_regular_file() ? std::to_string(entry.file_size()) : std::string("dir")));
  }
  return entries;
}

std::string read(const fs::path& path) {
  std::ifstream file(path);
  return {std::istreambuf_iterator<char>(file), {}};
}

void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// A small shear scene file; `extra` replaces or adds lines (TOML allows a
// table's keys only once, so the tables are written whole here).
std::string shear_scene(const std::string& particles = "count = 32\nvolume_fraction = 0.3",
                        const std::string& sampling = "stress_every = 10", const std::string& run = "",
                        const std::string& time = "dt = 0.02\nsteps = 50") {
  return "name = \"tiny\"\nkind = \"shear\"\n\n[particles]\n" + particles +
         "\n\n[contact]\nmodel = \"series\"\nstiffness = 1.0\nratio = 0.3\n\n[flow]\nshear_rate = 0.01\n\n[time]\n" +
         time + "\n\n[sampling]\nprofile_bins = 4\n" + sampling + "\n\n[run]\noutput = \"out\"\n" + run + "\n";
}

// shear_scene() with contact.scheme = `scheme` (a TOML value, quoted or not), on line 12.
std::string scheme_scene(const std::string& scheme) {
  std::string text = shear_scene();
  const std::string ratio = "ratio = 0.3\n";
  return text.replace(text.find(ratio), ratio.size(), ratio + "scheme = " + scheme + "\n");
}

// One row of the table. `files` are written into the working folder first
// (name, contents); "{dir}" in the arguments is replaced by that folder.
struct Row {
  std::string name;
  std::string arguments;
  int status;
  std::string message;  // regular expression, searched in the output
  std::vector<std::pair<std::string, std::string>> files{};
  bool writes_nothing = true;
  friend void PrintTo(const Row& row, std::ostream* out) { *out << row.arguments; }
};

class BadInput : public ::testing::TestWithParam<Row> {};

TEST_P(BadInput, ExitStatusMessageAndNothingWritten) {
  const Row& row = GetParam();
  Scratch scratch;
  // A name ending in '/' is a folder.
  for (const auto& [name, contents] : row.files) {
    if (name.ends_with('/')) {
      fs::create_directories(scratch.path() / name);
    } else {
      write(scratch.path() / name, contents);
    }
  }
  const auto before = listing(scratch.path());
  std::string arguments = row.arguments;
  for (std::size_t at; (at = arguments.find("{dir}")) != std::string::npos;) {
    arguments.replace(at, 5, scratch.path().string());
  }
  const Outcome outcome = run_in(scratch.path(), arguments);
  EXPECT_EQ(outcome.status, row.status) << arguments << "\n" << outcome.output;
  EXPECT_TRUE(std::regex_search(outcome.output, std::regex(row.message))) << "expected /" << row.message << "/ in\n"
                                                                          << outcome.output;
  if (row.writes_nothing) {
    EXPECT_EQ(listing(scratch.path()), before) << arguments;
  }
}

const std::string kTiny = "--n 32 --phi 0.3 --packing-sweeps 10 --quiet";

INSTANTIATE_TEST_SUITE_P(
    Table, BadInput,
    ::testing::Values(
        // Blow-ups that used to exit 0 with sigma_xx of -3e21 and -4e40: stopped,
        // status 1, naming the step, the particle and its speed.
        Row{"blowup_oracle", "shear --n 108 --phi 0.7 --shear-rate 1 --dt 0.2 --steps 3000 --kernel oracle --quiet", 1,
            "unstable at step [0-9]+ .*particle [0-9]+ moves at [0-9.]+ relative to the mean flow.*above the speed "
            "limit 6"},
        Row{"blowup_cells",
            "shear --n 108 --phi 0.7 --shear-rate 1 --dt 0.5 --steps 3000 --kernel cells-coloured --quiet", 1,
            "unstable at step [0-9]+ .*particle [0-9]+ moves at"},
        // Far outside the model: refused with the reason; out of regime: warned.
        Row{"shear_rate_1000", "shear " + kTiny + " --shear-rate 1000 --out out", 2,
            "gamma T_n = 1000\\) is out of range: \\|gamma T_n\\| must be at most 2"},
        Row{"shear_rate_warned", "shear --n 32 --phi 0.3 --packing-sweeps 10 --steps 20 --shear-rate 0.5", 0,
            "warning: gamma T_n = 0.5 is above 0.1.*\\n.*warning: gamma T_r = 1.667 is 1 or more"},
        // No samples: refused with the range instead of zeros.
        Row{"sample_every_0", "shear " + kTiny + " --sample-every 0 --out out", 2,
            "sample interval = 0 is out of range: it must be an integer in \\[1, "},
        Row{"sample_longer_than_run", "shear " + kTiny + " --steps 100 --sample-every 200 --out out", 2,
            "sample interval = 200 steps is out of range: no sample falls after the warm-up \\(steps 1 to 100\\); it "
            "must be in \\[1, 100\\]"},
        Row{"steps_1", "shear " + kTiny + " --steps 1 --out out", 2, "no sample falls after the warm-up"},
        // An empty output path would mean the current folder (or, for shear, no
        // output at all): refused by name.
        Row{"shear_out_empty", "shear " + kTiny + " --steps 20 --out ''", 2, "--out = \"\" is empty"},
        Row{"curves_out_empty", "curves --out ''", 2, "--out = \"\" is empty"},
        Row{"export_out_empty", "export-lammps --n 32 --out ''", 2, "--out = \"\" is empty"},
        Row{"sample_after_warmup", "shear " + kTiny + " --steps 100 --warmup 95 --sample-every 13 --out out", 2,
            "no sample falls after the warm-up \\(steps 96 to 100\\); it must be in \\[1, 5\\]"},
        Row{"scene_sample_longer",
            "run scene.toml --quiet",
            2,
            "no sample falls after the warm-up",
            {{"scene.toml", shear_scene("count = 32\nvolume_fraction = 0.3", "stress_every = 80")}}},
        // Memory: refused up front with the estimate and the machine's memory.
        Row{"n_1e9", "shear --n 1000000000 --steps 10 --quiet --out out", 2,
            "the run needs an estimated [0-9.]+ GiB \\(particles .*\\), more than this machine's [0-9.]+ GiB"},
        Row{"n_9e18", "shear --n 9200000000000000000 --steps 10 --quiet --out out", 2,
            "particles N = 9200000000000000000 is out of range: it must be an integer in \\[2, 2147483647\\]"},
        Row{"plan_n_1e9",
            "plan scene.toml",
            2,
            "the run needs an estimated .* GiB",
            {{"scene.toml", shear_scene("count = 1000000000\nvolume_fraction = 0.5")}}},
        Row{"plan_count_9e18",
            "plan scene.toml",
            2,
            "particles.count = 9200000000000000000 is out of range",
            {{"scene.toml", shear_scene("count = 9200000000000000000\nvolume_fraction = 0.5")}}},
        Row{"plan_shows_memory",
            "plan scene.toml",
            0,
            "memory     [0-9.e+-]+ [KMG]iB \\(particles .*neighbour lists .*cells .*samples .*\\) estimated, of this "
            "machine's",
            {{"scene.toml", shear_scene()}}},
        // Exception texts: a folder as a checkpoint names the file.
        Row{"checkpoint_is_folder",
            "shear " + kTiny + " --steps 20 --checkpoint ckpt",
            2,
            "checkpoint ckpt is a folder: it must name a file",
            {{"ckpt/", ""}}},
        // Numbers that wrapped to 2^64 - 1 or to one thread.
        Row{"seed_minus_1", "shear " + kTiny + " --seed -1 --out out", 2,
            "seed = -1 is out of range: it must be an integer in \\[0, 18446744073709551615\\]"},
        Row{"sample_every_minus_1", "shear " + kTiny + " --sample-every -1 --out out", 2,
            "sample interval = -1 is out of range"},
        Row{"steps_minus_1", "shear " + kTiny + " --steps -1 --out out", 2, "steps = -1 is out of range"},
        Row{"export_seed_minus_1", "export-lammps " + kTiny + " --seed -1 --out out", 2, "seed = -1 is out of range"},
        // --threads 0 is refused as a thread count, not blamed on a kernel.
        Row{"plan_threads_0",
            "plan scene.toml --threads 0",
            2,
            "threads = 0 is out of range: it must be an integer in \\[1, 2147483647\\]",
            {{"scene.toml", shear_scene()}}},
        // Every integer option reads decimal and refuses a negative (these wrapped to 2^64 - 1).
        Row{"plan_steps_minus_1",
            "plan scene.toml --steps -1",
            2,
            "steps = -1 is out of range: it must be an integer in \\[1, ",
            {{"scene.toml", shear_scene()}}},
        Row{"run_steps_minus_1",
            "run scene.toml --steps -1",
            2,
            "steps = -1 is out of range",
            {{"scene.toml", shear_scene()}}},
        Row{"dump_every_minus_1", "shear " + kTiny + " --dump-every -1 --out out", 2,
            "dump interval = -1 is out of range: it must be an integer in \\[0, "},
        Row{"accuracy_seed_minus_1", "accuracy --seed -1 --out out", 2, "seed = -1 is out of range"},
        Row{"packing_sweeps_minus_1", "shear --n 32 --quiet --packing-sweeps -1 --out out", 2,
            "packing sweeps = -1 is out of range: it must be an integer in \\[0, 2147483647\\]"},
        Row{"jobs_hex", "rheology study.toml --jobs 0x2 --list", 2, "--jobs = 0x2 is out of range"},
        // Messages that state the rule that was broken.
        Row{"scene_name_empty",
            "plan scene.toml",
            2,
            "name = \"\" is not allowed: the name is the default output folder",
            {{"scene.toml", "name = \"\"" + shear_scene().substr(shear_scene().find('\n'))}}},
        Row{"collision_phase_1",
            "plan c.toml",
            2,
            "collision.phase = 1 is out of range: it must be in \\[0, 1\\)",
            {{"c.toml",
              "name = \"c\"\nkind = \"collision\"\n\n[contact]\nmodel = \"series\"\nstiffness = 1.0\nratio = "
              "0.3\n\n[time]\ndt = 0.02\n\n[collision]\nphase = 1\n\n[run]\noutput = \"out\"\n"}}},
        Row{"only_bad_regex",
            "rheology study.toml --only '(' --list",
            2,
            "--only = '\\(' is not a regular expression",
            {{"study.toml",
              shear_scene("count = 32\nvolume_fraction = 0.3", "stress_every = 10", "kernel = \"oracle\"") +
                  "\n[study]\nvolume_fractions = [0.3]\nshear_rates = [0.02]\nstrain = 0.4\n"
                  "window_strain = 0.1\n"}}},
        // contact.scheme: a bad name at its line and column, with the six names.
        Row{"scene_scheme_unknown",
            "run scene.toml",
            2,
            "scene.toml:12:10: contact.scheme = \"rk4\" is not allowed: it must be one of exp-touch, exp-event, "
            "exp-step, euler-touch, euler-event, euler-step",
            {{"scene.toml", scheme_scene("\"rk4\"")}}},
        Row{"scene_scheme_wrong_type",
            "plan scene.toml",
            2,
            "contact.scheme = 3 has the wrong type: expected a string",
            {{"scene.toml", scheme_scene("3")}}},
        Row{"scene_threads_wrap",
            "plan scene.toml",
            2,
            "run.threads = 4294967297 is out of range: it must be an integer in \\[1, 2147483647\\]",
            {{"scene.toml",
              shear_scene("count = 32\nvolume_fraction = 0.3", "stress_every = 10", "threads = 4294967297")}}},
        Row{"plan_missing_benchmarks",
            "plan scene.toml --benchmarks MISSING.csv",
            2,
            "benchmark table MISSING.csv does not exist",
            {{"scene.toml", shear_scene()}}},
        // The small ones.
        // The critical ratio is the row where `sticks` flips: the parallel pair
        // sticks below it (at ratio 0, an infinite dashpot), the series pair above.
        Row{"curves_parallel_label", "curves --model parallel --points 2", 0, "\n0,nan,0,1\n"},
        Row{"curves_series_label", "curves --points 2", 0, "\n0,2\\.22[0-9]*,1,0\n"},
        Row{"phi_above_fcc", "shear " + std::string("--n 32 --quiet") + " --phi 0.7405 --out out", 2,
            "phi = 0.7405 is out of range: it must be in \\(0, 0.74048\\]"},
        Row{"phi_help_agrees", "shear --help", 0, "Volume fraction, in \\(0, 0.74048\\]"},
        // A file that exists but cannot be read (as root, permissions do not
        // stop a read: /proc/self/mem fails its first read with EIO): the
        // message names the file and the reason, not libstdc++'s
        // "basic_filebuf::underflow".
        Row{"unreadable_scene", "run /proc/self/mem", 2,
            "scene file /proc/self/mem cannot be read: Input/output error"},
        Row{"unreadable_study", "rheology /proc/self/mem --list", 2,
            "study file /proc/self/mem cannot be read: Input/output error"},
        Row{"version", "--version", 0,
            "shearbench [0-9]+\\.[0-9]+\\.[0-9]+\\ngit revision ([0-9a-f]{12}(-modified)?|unknown)\\nbuild type "
            "[A-Za-z]+\\ncompiler .*\\nflags "
            ".*-W"},
        Row{"default_kernel_is_planned", "shear --n 32 --phi 0.3 --packing-sweeps 10 --steps 20", 0,
            "kernel [a-z-]+ on [0-9] thread\\(s\\), the planner's choice"},
        Row{"export_sample_every_0", "export-lammps " + kTiny + " --sample-every 0 --out out", 2,
            "sample interval = 0 is out of range: it must be an integer in \\[1, "}),
    [](const auto& test) { return test.param.name; });

// A run without samples (sampling.stress_every = 0: sampling off) reports null,
// not zeros; the profile's empty bins are nan, with counts and standard errors.
TEST(NoSamples, ReportedAsNullAndNanNotZero) {
  Scratch scratch;
  write(scratch.path() / "scene.toml", shear_scene("count = 32\nvolume_fraction = 0.3", "stress_every = 0"));
  const Outcome outcome = run_in(scratch.path(), "run scene.toml --quiet");
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  const auto summary = nlohmann::json::parse(read(scratch.path() / "out" / "summary.json"));
  EXPECT_EQ(summary["averaged_samples"], 0);
  EXPECT_TRUE(summary["stress"]["total"].is_null()) << summary["stress"];
  EXPECT_TRUE(summary["mean_contacts_per_particle"].is_null());
  for (const auto& bin : summary["velocity_profile"]) EXPECT_TRUE(bin.is_null()) << summary["velocity_profile"];
  const std::string profile = read(scratch.path() / "out" / "velocity_profile.csv");
  EXPECT_NE(profile.find("z,velocity_x,affine,count,standard_error\n"), std::string::npos) << profile;
  std::istringstream lines(profile.substr(profile.find("standard_error\n") + 15));
  int rows = 0;
  for (std::string line; std::getline(lines, line); ++rows) {
    EXPECT_NE(line.find(",nan,"), std::string::npos) << line;   // velocity_x
    EXPECT_NE(line.find(",0,nan"), std::string::npos) << line;  // count 0, no standard error
  }
  EXPECT_EQ(rows, 4);
}

TEST(Profile, HasPerBinCountsAndStandardErrors) {
  Scratch scratch;
  write(scratch.path() / "scene.toml", shear_scene("count = 108\nvolume_fraction = 0.5", "stress_every = 5",
                                                   "kernel = \"oracle\"", "dt = 0.02\nsteps = 100"));
  const Outcome outcome = run_in(scratch.path(), "run scene.toml --quiet");
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  const std::string profile = read(scratch.path() / "out" / "velocity_profile.csv");
  std::istringstream lines(profile.substr(profile.find("standard_error\n") + 15));
  double counted = 0.0;
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> fields;
    std::stringstream split(line);
    for (std::string field; std::getline(split, field, ',');) fields.push_back(field);
    ASSERT_EQ(fields.size(), 5u) << line;
    counted += std::stod(fields[3]);
    if (std::stod(fields[3]) > 0.0) {
      EXPECT_NE(fields[1], "nan") << line;
      EXPECT_GT(std::stod(fields[4]), 0.0) << line;
    }
  }
  // 20 samples after the warm-up of 0 steps, each seeing all 108 particles.
  EXPECT_EQ(counted, 20.0 * 108.0);
}

// A collision scene's run prints the analytic and simulated values, and its
// collision.json carries both with units.
TEST(CollisionScene, RunWritesAnalyticValuesAndUnits) {
  Scratch scratch;
  write(scratch.path() / "c.toml",
        "name = \"c\"\nkind = \"collision\"\n\n[contact]\nmodel = \"series\"\nstiffness = 1.0\nratio = "
        "0.3\n\n[time]\ndt = 0.02\n\n"
        "[run]\noutput = \"out\"\n");
  const Outcome outcome = run_in(scratch.path(), "run c.toml");
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  EXPECT_TRUE(std::regex_search(outcome.output, std::regex("analytic   T_c/T_n = [0-9.]+ +e = 0\\.[0-9]+")))
      << outcome.output;
  EXPECT_TRUE(std::regex_search(outcome.output, std::regex("simulated  T_c/T_n = [0-9.]+ +e = 0\\.[0-9]+")))
      << outcome.output;
  const auto json = nlohmann::json::parse(read(scratch.path() / "out" / "collision.json"));
  EXPECT_TRUE(json["analytic"]["contact_time"].is_number()) << json;
  EXPECT_TRUE(json["analytic"]["restitution"].is_number()) << json;
  EXPECT_TRUE(json["simulated"]["restitution"].is_number()) << json;
  EXPECT_NE(json["units"].get<std::string>().find("T_n"), std::string::npos) << json;
  EXPECT_LT(std::abs(json["error"]["restitution"].get<double>()), 0.05) << json;
}

// A scene's contact.scheme is the run's: summary.json names it (the plain
// exp-touch without the key).
TEST(SceneScheme, RunUsesTheScenesScheme) {
  Scratch scratch;
  write(scratch.path() / "plain.toml", shear_scene());
  write(scratch.path() / "event.toml", scheme_scene("\"exp-event\""));
  const Outcome plain = run_in(scratch.path(), "run plain.toml --quiet --json --kernel oracle --out plain");
  ASSERT_EQ(plain.status, 0) << plain.output;
  const Outcome event = run_in(scratch.path(), "run event.toml --quiet --json --kernel oracle --out event");
  ASSERT_EQ(event.status, 0) << event.output;
  const auto plain_summary = nlohmann::json::parse(read(scratch.path() / "plain" / "summary.json"));
  const auto event_summary = nlohmann::json::parse(read(scratch.path() / "event" / "summary.json"));
  EXPECT_EQ(plain_summary["parameters"]["scheme"], "exp-touch");
  EXPECT_EQ(event_summary["parameters"]["scheme"], "exp-event");
}

// summary.json records the build flags and every kernel/threads stretch of a
// resumed run.
TEST(Summary, FlagsAndEveryKernelSegmentOfAResume) {
  Scratch scratch;
  const std::string flags = "shear --n 32 --phi 0.3 --packing-sweeps 10 --quiet --json --checkpoint ck.bin";
  const Outcome first = run_in(scratch.path(), flags + " --steps 100 --kernel oracle");
  ASSERT_EQ(first.status, 0) << first.output;
  const Outcome second = run_in(scratch.path(), flags + " --steps 200 --kernel soa");
  ASSERT_EQ(second.status, 0) << second.output;
  const auto summary = nlohmann::json::parse(second.output);
  EXPECT_NE(summary["build"]["flags"].get<std::string>().find("-O"), std::string::npos) << summary["build"];
  const auto& segments = summary["segments"];
  ASSERT_EQ(segments.size(), 2u) << segments;
  EXPECT_EQ(segments[0]["kernel"], "oracle");
  EXPECT_EQ(segments[0]["first_step"], 1);
  EXPECT_EQ(segments[0]["last_step"], 100);
  EXPECT_EQ(segments[1]["kernel"], "soa");
  EXPECT_EQ(segments[1]["first_step"], 101);
  EXPECT_EQ(segments[1]["last_step"], 200);
}

// A resumed run's summary reports its stepping time and rate twice: over the
// whole run (every invocation and kernel) and for this invocation alone, whose
// steps are only the ones it took after the checkpoint.
TEST(Summary, AResumeReportsThisInvocationsStepsTimeAndRateBesideTheWholeRuns) {
  Scratch scratch;
  const std::string flags = "shear --n 32 --phi 0.3 --packing-sweeps 10 --quiet --checkpoint ck.bin";
  const Outcome first = run_in(scratch.path(), flags + " --json --steps 100 --kernel oracle");
  ASSERT_EQ(first.status, 0) << first.output;
  const auto one = nlohmann::json::parse(first.output);
  EXPECT_EQ(one["invocation_steps"], 100) << one;
  EXPECT_EQ(one["invocation_wall_seconds"], one["wall_seconds"]) << one;
  EXPECT_EQ(one["invocation_particle_steps_per_second"], one["particle_steps_per_second"]) << one;
  EXPECT_EQ(one["invocation_serial_steps"], 0) << "one thread has no team: " << one;

  const Outcome second = run_in(scratch.path(), flags + " --json --steps 160 --kernel soa");
  ASSERT_EQ(second.status, 0) << second.output;
  const auto two = nlohmann::json::parse(second.output);
  ASSERT_TRUE(two["resumed"].get<bool>()) << two;
  EXPECT_EQ(two["invocation_steps"], 60) << two;
  const double whole = two["wall_seconds"].get<double>();
  const double own = two["invocation_wall_seconds"].get<double>();
  ASSERT_GT(own, 0.0) << two;
  // The whole run's time is the first invocation's plus this one's (summed in
  // another order, so equal to rounding).
  EXPECT_NEAR(whole, one["wall_seconds"].get<double>() + own, 1e-12 * whole) << two;
  const double own_rate = two["invocation_particle_steps_per_second"].get<double>();
  EXPECT_NEAR(own_rate, 32.0 * 60.0 / own, 1e-12 * own_rate) << two;
  const double whole_rate = two["particle_steps_per_second"].get<double>();
  EXPECT_NEAR(whole_rate, 32.0 * 160.0 / whole, 1e-12 * whole_rate) << two;

  // The printed summary names this invocation's steps beside the whole run's rate.
  const Outcome third = run_in(scratch.path(), flags + " --steps 170 --kernel soa");
  ASSERT_EQ(third.status, 0) << third.output;
  EXPECT_TRUE(std::regex_search(third.output, std::regex("particle-steps/s over the whole run; this invocation 10 "
                                                         "steps, [0-9.e+]+ particle-steps/s")))
      << third.output;

  // Resuming a finished run takes no steps: no rate of its own, not a zero.
  const Outcome fourth = run_in(scratch.path(), flags + " --json --steps 170 --kernel soa");
  ASSERT_EQ(fourth.status, 0) << fourth.output;
  const auto four = nlohmann::json::parse(fourth.output);
  EXPECT_EQ(four["invocation_steps"], 0) << four;
  EXPECT_EQ(four["invocation_wall_seconds"], 0.0) << four;
  EXPECT_TRUE(four["invocation_particle_steps_per_second"].is_null()) << four;
  EXPECT_GT(four["particle_steps_per_second"].get<double>(), 0.0) << four;
}

// A 2-thread run's summary counts the steps its adaptive team ran on one
// thread; which ones depends on the machine's load, so only the bound is fixed.
TEST(Summary, CountsTheStepsOfATeamThatRanOnOneThread) {
  Scratch scratch;
  const Outcome run = run_in(scratch.path(),
                             "shear --n 108 --phi 0.3 --packing-sweeps 10 --quiet --json --steps 200 "
                             "--kernel soa --threads 2");
  ASSERT_EQ(run.status, 0) << run.output;
  const auto summary = nlohmann::json::parse(run.output);
  ASSERT_TRUE(summary["invocation_serial_steps"].is_number_unsigned()) << summary;
  EXPECT_LE(summary["invocation_serial_steps"].get<std::uint64_t>(), 200u) << summary;
}

// summary.json (and --json) report where this invocation's kernel time went,
// phase by phase: nonnegative seconds that sum with `other` to the wall time,
// the matching fractions, and a pair loop that took time.
TEST(Summary, ReportsTheKernelsPhaseTimes) {
  Scratch scratch;
  const Outcome run =
      run_in(scratch.path(), "shear --n 32 --phi 0.3 --packing-sweeps 10 --quiet --steps 50 --kernel aos --out out");
  ASSERT_EQ(run.status, 0) << run.output;
  const auto summary = nlohmann::json::parse(read(scratch.path() / "out" / "summary.json"));
  ASSERT_TRUE(summary.contains("phases")) << summary;
  const auto& phases = summary["phases"];
  const double wall = summary["invocation_wall_seconds"].get<double>();
  ASSERT_GT(wall, 0.0);
  double seconds = 0.0, fraction = 0.0;
  for (const char* name : {"rebuild", "pair_loop", "net_forces", "integration", "sampling", "barrier", "other"}) {
    ASSERT_TRUE(phases.contains(name)) << name << ": " << phases;
    const auto& phase = phases[name];
    EXPECT_GE(phase["seconds"].get<double>(), 0.0) << name;
    EXPECT_NEAR(phase["fraction"].get<double>(), phase["seconds"].get<double>() / wall, 1e-12) << name;
    EXPECT_NEAR(phase["per_step_us"].get<double>(), 1e6 * phase["seconds"].get<double>() / 50.0, 1e-9) << name;
    seconds += phase["seconds"].get<double>();
    fraction += phase["fraction"].get<double>();
  }
  EXPECT_NEAR(seconds, wall, 1e-9 * wall + 1e-12) << phases;
  EXPECT_NEAR(fraction, 1.0, 1e-9) << phases;
  EXPECT_GT(phases["pair_loop"]["seconds"].get<double>(), 0.0) << phases;
  EXPECT_GT(phases["integration"]["seconds"].get<double>(), 0.0) << phases;
}

// A dilute box's packing no longer allocates for its empty volume (10^8 cells
// of width r0 at phi = 1e-6, N = 256): under a 1 GiB address-space limit the
// run (oracle: no cells of its own) completes.
TEST(DiluteBox, PacksWithinAGigabyte) {
  Scratch scratch;
  // run_in starts the command with the executable: `kernels` is a harmless first command.
  const Outcome outcome =
      run_in(scratch.path(), "kernels >/dev/null && ulimit -v 1048576 && " + std::string(SHEARBENCH_EXECUTABLE) +
                                 " shear --kernel oracle --phi 1e-6 --n 256 --steps 10 --quiet");
  EXPECT_EQ(outcome.status, 0) << outcome.output;
}

}  // namespace
