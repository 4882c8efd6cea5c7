// The command line as a user meets it: bad input exits non-zero with a message
// naming the value and writes nothing; good input gives the documented JSON.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "support/run_command.hpp"
#include <nlohmann/json.hpp>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {
namespace {

using Outcome = test::CommandOutcome;  // output: standard output and error together

Outcome run(const std::string& arguments) {
  return test::run_shell(std::string(SHEARBENCH_EXECUTABLE) + " " + arguments + " 2>&1");
}

// Unique to this process, so that concurrent runs of the suite do not collide.
std::filesystem::path scratch(const std::string& name) {
  const auto dir =
      std::filesystem::path(::testing::TempDir()) / ("shearbench-cli-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

struct BadInput {
  std::string arguments;
  std::string expected;  // must appear in the message
};

class CommandLineRejects : public ::testing::TestWithParam<BadInput> {};

TEST_P(CommandLineRejects, ExitsNonZeroNamingTheValueAndWritesNothing) {
  const auto out = scratch("bad");
  const Outcome outcome = run(GetParam().arguments + " --out " + out.string());
  EXPECT_EQ(outcome.status, 2) << outcome.output;
  EXPECT_NE(outcome.output.find(GetParam().expected), std::string::npos) << outcome.output;
  EXPECT_FALSE(std::filesystem::exists(out)) << "wrote " << out;
}

INSTANTIATE_TEST_SUITE_P(
    BadValues, CommandLineRejects,
    ::testing::Values(
        BadInput{"shear --phi 0", "phi = 0"}, BadInput{"shear --phi -0.2", "phi = -0.2"},
        BadInput{"shear --phi 0.8", "phi = 0.8"}, BadInput{"shear --phi 0.7 --n 10000", "cannot be packed"},
        BadInput{"shear --n 4", "N = 4"}, BadInput{"shear --dt 0", "dt = 0"},
        BadInput{"shear --dt -0.01", "dt = -0.01"}, BadInput{"shear --ratio -1", "ratio T_n/T_r = -1"},
        BadInput{"shear --ratio inf", "inf"}, BadInput{"shear --steps 0", "steps = 0"},
        BadInput{"shear --kernel no-such", "no-such"}, BadInput{"shear --kernel oracle --threads 2", "threads = 2"},
        BadInput{"shear --contact-distance 1.5", "r0 = 1.5"}, BadInput{"shear --steps ten", "ten"},
        BadInput{"shear --n -5", "-5"}, BadInput{"shear --model bogus", "bogus"},
        BadInput{"shear --no-such-flag", "no-such-flag"},
        // Above the leapfrog limit 0.708435 T_n at phi 0.5, T_n/T_r 0.3 (shearbench/harness/stability.hpp).
        BadInput{"shear --dt 0.75",
                 "dt = 0.75 T_n is out of range: it must be below the stability limit 0.708435 T_n"}));

TEST(CommandLine, ShearBlowUpStopsNamingTheParticleAndKeepsTheLastGoodCheckpoint) {
  // dt = 2.8 T_n, four times the limit at phi 0.6: with the check off the
  // dense box blows up within a few tens of steps.
  const auto dir = scratch("blowup");
  std::filesystem::create_directories(dir);
  const auto checkpoint = dir / "run.ckpt";
  const std::string flags =
      "shear --n 108 --phi 0.6 --shear-rate 0.05 --dt 2.8 --steps 20000 --sample-every 1 "
      "--packing-sweeps 50 --quiet --checkpoint-every 1 --checkpoint " +
      checkpoint.string();
  const Outcome refused = run(flags);
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("--no-stability-check"), std::string::npos) << refused.output;
  EXPECT_FALSE(std::filesystem::exists(checkpoint));
  const Outcome outcome = run(flags + " --no-stability-check --out " + (dir / "out").string());
  EXPECT_EQ(outcome.status, 1) << outcome.output;
  EXPECT_NE(outcome.output.find("the run went unstable at step "), std::string::npos) << outcome.output;
  EXPECT_NE(outcome.output.find("particle "), std::string::npos) << outcome.output;
  const std::string kept = "checkpoint " + checkpoint.string() + " (step ";
  const auto at = outcome.output.find(kept);
  ASSERT_NE(at, std::string::npos) << outcome.output;
  EXPECT_NE(outcome.output.find("is the last good state and was kept; no results were written"), std::string::npos)
      << outcome.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "summary.json"));
  // The kept checkpoint resumes: rerunning with enough steps to stop right
  // there reports the same step and nothing unstable.
  const std::uint64_t good = std::stoull(outcome.output.substr(at + kept.size()));
  EXPECT_GT(good, 0u) << outcome.output;
  const std::string again = "shear --n 108 --phi 0.6 --shear-rate 0.05 --dt 2.8 --steps " + std::to_string(good) +
                            " --sample-every 1 --packing-sweeps 50 --quiet --no-stability-check --json --checkpoint " +
                            checkpoint.string();
  const Outcome resumed = run(again);
  EXPECT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("\"resumed\": true"), std::string::npos) << resumed.output;
  std::filesystem::remove_all(dir);
}

TEST(CommandLine, CollideRejectsBadValues) {
  for (const BadInput& bad :
       {BadInput{"collide --ratio -1", "-1"}, BadInput{"collide --ratio 0.3 --dt 0", "dt = 0"},
        BadInput{"collide --ratio x", "x"}, BadInput{"collide", "--ratio"},
        BadInput{"collide --ratio 0.3 --kernel nope", "nope"}, BadInput{"collide --ratio 0.3 --phase 1", "phase = 1"},
        BadInput{"collide --ratio 0 --model parallel", "ratio T_n/T_r = 0"},
        BadInput{"collide --ratio 0.3 --scheme rk4", "rk4"},
        BadInput{"collide --ratio 200 --dt 0.02 --scheme euler-touch", "dt <= 2 T_r = 0.01"},
        BadInput{"collide --ratio 2 --model parallel --scheme exp-event", "applies to the series model only"},
        BadInput{"collide --ratio 0.3 --precision float",
                 "precision = float is not available for kernel 'oracle': the kernels in float "
                 "are simd-float"},
        BadInput{"accuracy --ratios 0.6", "ratio T_n/T_r = 0.6"}, BadInput{"accuracy --steps 0.2", "dt = 0.2"}}) {
    const Outcome outcome = run(bad.arguments);
    EXPECT_EQ(outcome.status, 2) << bad.arguments;
    EXPECT_NE(outcome.output.find(bad.expected), std::string::npos) << bad.arguments << "\n" << outcome.output;
  }
}

TEST(CommandLine, CollideJsonHasAnalyticAndSimulatedValues) {
  const Outcome outcome = run("collide --ratio 0.3 --dt 0.01 --json");
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  const auto json = nlohmann::json::parse(outcome.output);
  const double analytic = json["analytic"]["contact_time"];
  const double simulated = json["simulated"]["contact_time"];
  EXPECT_NEAR(simulated, analytic, 1e-4);
  EXPECT_NEAR(json["simulated"]["restitution"].get<double>(), json["analytic"]["restitution"].get<double>(), 1e-2);
  EXPECT_EQ(json["parameters"]["ratio"], 0.3);
  EXPECT_EQ(json["parameters"]["model"], "series");
}

// Every scheme is selectable by name and listed in --help; the corrected
// events and float precision change the result as the study says.
TEST(CommandLine, CollideTakesSchemeAndPrecision) {
  const Outcome help = run("collide --help");
  ASSERT_EQ(help.status, 0) << help.output;
  for (const NamedScheme& s : kContactSchemes) EXPECT_NE(help.output.find(std::string(s.name)), std::string::npos);
  const Outcome plain = run("collide --ratio 0.5 --dt 0.02 --phase 0.3 --json");
  const Outcome corrected = run("collide --ratio 0.5 --dt 0.02 --phase 0.3 --scheme exp-event --json");
  const Outcome single =
      run("collide --ratio 0.5 --dt 0.02 --phase 0.3 --scheme exp-event --kernel simd "
          "--precision float --json");
  const Outcome coloured =
      run("collide --ratio 0.5 --dt 0.02 --phase 0.3 --scheme exp-event --kernel cells-coloured --json");
  ASSERT_EQ(coloured.status, 0) << coloured.output;
  ASSERT_EQ(plain.status, 0) << plain.output;
  ASSERT_EQ(corrected.status, 0) << corrected.output;
  ASSERT_EQ(single.status, 0) << single.output;
  const auto p = nlohmann::json::parse(plain.output), c = nlohmann::json::parse(corrected.output),
             f = nlohmann::json::parse(single.output);
  const double e = p["analytic"]["restitution"];
  EXPECT_GT(std::fabs(p["simulated"]["restitution"].get<double>() / e - 1.0), 1e-2);
  EXPECT_LT(std::fabs(c["simulated"]["restitution"].get<double>() / e - 1.0), 1e-3);
  // cells-coloured runs the corrected events too, to the oracle's round-off.
  EXPECT_NEAR(nlohmann::json::parse(coloured.output)["simulated"]["restitution"].get<double>(),
              c["simulated"]["restitution"].get<double>(), 1e-9);
  EXPECT_EQ(c["parameters"]["scheme"], "exp-event");
  EXPECT_EQ(f["parameters"]["kernel"], "simd-float");
  EXPECT_EQ(f["parameters"]["precision"], "float");
  const double e_float = f["simulated"]["restitution"], e_double = c["simulated"]["restitution"];
  EXPECT_NE(e_float, e_double);
  EXPECT_NEAR(e_float, e_double, 1e-3 * e);
}

TEST(CommandLine, CollideJsonReportsStickingAsNull) {
  const Outcome outcome = run("collide --ratio 0.6 --json");
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  const auto json = nlohmann::json::parse(outcome.output);
  EXPECT_TRUE(json["analytic"]["contact_time"].is_null());
  EXPECT_TRUE(json["simulated"]["contact_time"].is_null());
  EXPECT_EQ(json["analytic"]["restitution"], 0.0);
}

TEST(CommandLine, ShearWritesItsFilesAndPrintsTheSummary) {
  const auto out = scratch("good");
  const Outcome outcome =
      run("shear --n 108 --phi 0.5 --steps 300 --sample-every 10 --packing-sweeps 20 --json "
          "--out " +
          out.string());
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  const auto json = nlohmann::json::parse(outcome.output);
  for (const char* key : {"collisional", "streaming", "total"}) EXPECT_TRUE(json["stress"][key].contains("xz")) << key;
  EXPECT_GT(json["particle_steps_per_second"].get<double>(), 0.0);
  EXPECT_EQ(json["parameters"]["n"], 108);
  for (const char* file : {"stress_series.csv", "velocity_profile.csv", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out / file)) << file;
  }
  // 300 steps sampled every 10: 30 rows after the header line (no comment lines).
  std::FILE* series = std::fopen((out / "stress_series.csv").c_str(), "r");
  ASSERT_NE(series, nullptr);
  int lines = 0;
  for (int c; (c = std::fgetc(series)) != EOF;) lines += c == '\n';
  std::fclose(series);
  EXPECT_EQ(lines, 31);
  std::filesystem::remove_all(out);
}

TEST(SceneValidation, RejectsNonPositiveStiffnessDashpotMassAndStep) {
  const auto rejects = [](auto change, const std::string& expected) {
    ShearScene scene;
    change(scene);
    try {
      validate(scene);
      ADD_FAILURE() << "accepted: " << expected;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(expected), std::string::npos) << error.what();
    }
  };
  rejects([](ShearScene& s) { s.law.stiffness = 0.0; }, "stiffness K = 0");
  rejects([](ShearScene& s) { s.law.stiffness = -1.0; }, "stiffness K = -1");
  rejects([](ShearScene& s) { s.law.dashpot = 0.0; }, "dashpot R = 0");
  rejects([](ShearScene& s) { s.law.dashpot = -2.0; }, "dashpot R = -2");
  rejects([](ShearScene& s) { s.mass = 0.0; }, "mass m = 0");
  rejects([](ShearScene& s) { s.mass = -1.0; }, "mass m = -1");
  rejects([](ShearScene& s) { s.dt = 0.0; }, "time step dt = 0");
  rejects([](ShearScene& s) { s.radius = -1.0; }, "radius a = -1");
  rejects(
      [](ShearScene& s) {
        s.model = ContactModel::parallel;
        s.law.dashpot = std::numeric_limits<double>::infinity();
      },
      "dashpot R = inf");
}

}  // namespace
}  // namespace shearbench

namespace shearbench {
namespace {

std::string read_text(const std::filesystem::path& path) {
  std::FILE* file = std::fopen(path.c_str(), "r");
  if (!file) return {};
  std::string text;
  for (int c; (c = std::fgetc(file)) != EOF;) text += static_cast<char>(c);
  std::fclose(file);
  return text;
}

TEST(CommandLine, RunWritesTheSceneThePlanAndProvenanceAndRepeatsBitForBit) {
  const std::string scene = std::string(SHEARBENCH_SOURCE_DIR) + "/suite/scenes/paper-108-phi0.579-e0.6.toml";
  const auto first = scratch("run-a"), second = scratch("run-b");
  for (const auto& out : {first, second}) {
    const Outcome outcome = run("run " + scene + " --steps 400 --quiet --out " + out.string());
    ASSERT_EQ(outcome.status, 0) << outcome.output;
  }
  for (const char* file : {"scene.toml", "plan.json", "summary.json", "stress_series.csv", "checkpoint.bin"}) {
    EXPECT_TRUE(std::filesystem::exists(first / file)) << file;
  }
  const auto summary = nlohmann::json::parse(read_text(first / "summary.json"));
  EXPECT_EQ(summary["provenance"]["seed"], 1);
  EXPECT_TRUE(summary["provenance"]["build"].contains("git_revision"));
  EXPECT_TRUE(summary["provenance"]["plan"].contains("kernel"));
  EXPECT_EQ(read_text(first / "scene.toml"), read_text(scene));
  EXPECT_EQ(read_text(first / "stress_series.csv"), read_text(second / "stress_series.csv"));
  // Running again resumes from the finished checkpoint: same numbers.
  const Outcome again = run("run " + scene + " --steps 400 --quiet --json --out " + first.string());
  ASSERT_EQ(again.status, 0) << again.output;
  const auto resumed = nlohmann::json::parse(again.output);
  EXPECT_TRUE(resumed["resumed"].get<bool>());
  EXPECT_EQ(resumed["stress"], summary["stress"]);
  std::filesystem::remove_all(first);
  std::filesystem::remove_all(second);
}

TEST(CommandLine, PlanAndRunACollisionScene) {
  const std::string scene = std::string(SHEARBENCH_SOURCE_DIR) + "/suite/scenes/collision-e0.6.toml";
  const Outcome plan = run("plan " + scene + " --json");
  ASSERT_EQ(plan.status, 0) << plan.output;
  EXPECT_FALSE(nlohmann::json::parse(plan.output)["lees_edwards"]["on"].get<bool>());
  const auto out = scratch("collision");
  const Outcome outcome = run("run " + scene + " --json --out " + out.string());
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  EXPECT_NEAR(nlohmann::json::parse(outcome.output)["simulated"]["restitution"].get<double>(), 0.6, 0.01);
  EXPECT_TRUE(std::filesystem::exists(out / "collision.json"));
  std::filesystem::remove_all(out);
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
}

// The planner's table comes from --benchmarks, else SHEARBENCH_BENCHMARKS, else
// benchmarks.csv beside the program (which the build puts there), never from
// the source tree; the plan names the one it used, or says it had none.
TEST(CommandLine, ThePlannerFindsItsTableByFlagVariableOrBesideTheProgramAndSaysWhich) {
  const auto dir = scratch("table");
  std::filesystem::create_directories(dir);
  // The program alone in a folder, away from its build.
  const auto program = dir / "shearbench";
  std::filesystem::copy_file(SHEARBENCH_EXECUTABLE, program);
  const std::string header = "mode,kernel,particles,phi,threads,particle_steps_per_s,ns_per_contact,speedup\n";
  const auto table_of = [&](const std::string& name, const std::string& kernel) {
    const auto file = dir / name;
    write_text(file, header + "full_step," + kernel + ",108,0.5,1,5e7,,\n");
    return file.string();
  };
  const auto scene = dir / "s.toml";
  write_text(scene,
             "name = \"s\"\n[particles]\ncount = 108\nvolume_fraction = 0.5\n[contact]\nstiffness = 1\n"
             "ratio = 0.3\n[flow]\nshear_rate = 0.01\n[time]\ndt = 0.02\nsteps = 20\n");
  const auto plan = [&](const std::string& environment, const std::string& flags) {
    const Outcome outcome =
        test::run_shell(environment + " " + program.string() + " plan " + scene.string() + " --json" + flags + " 2>&1");
    EXPECT_EQ(outcome.status, 0) << outcome.output;
    return outcome.status == 0 ? nlohmann::json::parse(outcome.output)
                               : nlohmann::json{{"kernel", {{"name", ""}}}, {"benchmark_table", nullptr}};
  };
  const std::string unset = "env -u SHEARBENCH_BENCHMARKS";

  const auto none = plan(unset, "");
  EXPECT_TRUE(none["benchmark_table"]["path"].is_null()) << none.dump();
  const std::string said = none["benchmark_table"]["source"].get<std::string>();
  EXPECT_NE(said.find("no benchmark table"), std::string::npos) << said;
  EXPECT_NE(said.find((dir / "benchmarks.csv").string()), std::string::npos) << said;
  EXPECT_NE(none["kernel"]["why"].get<std::string>().find("no benchmark data"), std::string::npos);
  // shear says it on standard error when it chooses the kernel itself.
  const Outcome sheared = test::run_shell(unset + " " + program.string() + " shear --n 32 --steps 20 2>&1");
  EXPECT_EQ(sheared.status, 0) << sheared.output;
  EXPECT_NE(sheared.output.find("the planner's choice: no benchmark data"), std::string::npos) << sheared.output;
  EXPECT_NE(sheared.output.find("no benchmark table"), std::string::npos) << sheared.output;

  const std::string beside = table_of("benchmarks.csv", "aos");
  const auto found = plan(unset, "");
  EXPECT_EQ(found["kernel"]["name"], "aos");
  EXPECT_EQ(found["benchmark_table"]["path"], beside);
  EXPECT_EQ(found["benchmark_table"]["source"], "beside the program");

  const std::string variable = table_of("variable.csv", "soa");
  const auto by_variable = plan("SHEARBENCH_BENCHMARKS=" + variable, "");
  EXPECT_EQ(by_variable["kernel"]["name"], "soa");
  EXPECT_EQ(by_variable["benchmark_table"]["source"], "SHEARBENCH_BENCHMARKS");

  const std::string flag = table_of("flag.csv", "simd");
  const auto by_flag = plan("SHEARBENCH_BENCHMARKS=" + variable, " --benchmarks " + flag);
  EXPECT_EQ(by_flag["kernel"]["name"], "simd");
  EXPECT_EQ(by_flag["benchmark_table"]["path"], flag);
  EXPECT_EQ(by_flag["benchmark_table"]["source"], "--benchmarks");

  const Outcome missing = test::run_shell("SHEARBENCH_BENCHMARKS=" + (dir / "absent.csv").string() + " " +
                                          program.string() + " plan " + scene.string() + " 2>&1");
  EXPECT_EQ(missing.status, 2) << missing.output;
  EXPECT_NE(missing.output.find("absent.csv does not exist"), std::string::npos) << missing.output;
  EXPECT_NE(missing.output.find("named by SHEARBENCH_BENCHMARKS"), std::string::npos) << missing.output;
  std::filesystem::remove_all(dir);
}

// shear --out writes the run as a scene file that `run` repeats step for step.
TEST(CommandLine, TheSceneFileThatShearWritesRepeatsTheRun) {
  const auto dir = scratch("repeat");
  const Outcome first =
      run("shear --n 108 --phi 0.55 --ratio 0.2 --shear-rate 0.02 --dt 0.015 --steps 300 --warmup 50 "
          "--sample-every 5 --seed 7 --kernel soa --threads 1 --quiet --out " +
          (dir / "shear").string());
  ASSERT_EQ(first.status, 0) << first.output;
  ASSERT_TRUE(std::filesystem::exists(dir / "shear" / "scene.toml"));
  const Outcome again =
      run("run " + (dir / "shear" / "scene.toml").string() + " --quiet --out " + (dir / "run").string());
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(read_text(dir / "run" / "stress_series.csv"), read_text(dir / "shear" / "stress_series.csv"));
  EXPECT_EQ(read_text(dir / "run" / "velocity_profile.csv"), read_text(dir / "shear" / "velocity_profile.csv"));
  const auto parameters = [](const std::filesystem::path& summary) {
    return nlohmann::json::parse(read_text(summary))["parameters"];
  };
  EXPECT_EQ(parameters(dir / "run" / "summary.json"), parameters(dir / "shear" / "summary.json"));
  std::filesystem::remove_all(dir);
}

// analyse: the suite's statistics of a CSV's columns, a shorter column ending at
// its first empty field; bad files and columns refused by name.
TEST(CommandLine, AnalyseGivesTheSuitesStatisticsOfEachColumn) {
  const auto dir = scratch("analyse");
  std::filesystem::create_directories(dir);
  std::string text = "flat,alternating\n";
  for (int k = 0; k < 16; ++k) text += k < 8 ? fmt::format("3,{}\n", k % 2 ? -1 : 1) : "3,\n";
  write_text(dir / "series.csv", text);
  const Outcome outcome = run("analyse " + (dir / "series.csv").string() + " --json");
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  const auto columns = nlohmann::json::parse(outcome.output)["columns"];
  EXPECT_EQ(columns["flat"]["samples"], 16);
  EXPECT_EQ(columns["flat"]["mean"], 3.0);
  EXPECT_EQ(columns["flat"]["standard_error"], 0.0);
  EXPECT_EQ(columns["flat"]["converged"], true);
  EXPECT_EQ(columns["alternating"]["samples"], 8);
  EXPECT_EQ(columns["alternating"]["mean"], 0.0);
  EXPECT_DOUBLE_EQ(columns["alternating"]["variance"].get<double>(), 8.0 / 7.0);  // N - 1

  const Outcome unknown = run("analyse " + (dir / "series.csv").string() + " --column sigma_xz");
  EXPECT_EQ(unknown.status, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("--column sigma_xz"), std::string::npos) << unknown.output;
  EXPECT_NE(unknown.output.find("flat, alternating"), std::string::npos) << unknown.output;
  write_text(dir / "bad.csv", "a,b\n1,2\n1,x\n");
  const Outcome bad = run("analyse " + (dir / "bad.csv").string());
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad.csv:3: column 'b' = 'x' is not a number"), std::string::npos) << bad.output;
  write_text(dir / "gap.csv", "a,b\n1,1\n,1\n2,1\n");
  const Outcome gap = run("analyse " + (dir / "gap.csv").string());
  EXPECT_EQ(gap.status, 2) << gap.output;
  EXPECT_NE(gap.output.find("gap.csv:4: column 'a' has a value after an empty field"), std::string::npos) << gap.output;
  write_text(dir / "short.csv", "a\n1\n2\n");
  const Outcome short_series = run("analyse " + (dir / "short.csv").string());
  EXPECT_EQ(short_series.status, 2) << short_series.output;
  EXPECT_NE(short_series.output.find("column 'a': "), std::string::npos) << short_series.output;
  std::filesystem::remove_all(dir);
}

// The build puts the main job's table beside the program.
TEST(CommandLine, TheBuildPutsTheMeasuredTableBesideTheProgram) {
  const auto beside = std::filesystem::path(SHEARBENCH_EXECUTABLE).parent_path() / "benchmarks.csv";
  const Outcome outcome =
      test::run_shell("env -u SHEARBENCH_BENCHMARKS " + std::string(SHEARBENCH_EXECUTABLE) + " plan " +
                      SHEARBENCH_SOURCE_DIR + "/suite/scenes/box-10976-phi0.6.toml --json");
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  const auto planned = nlohmann::json::parse(outcome.output);
  EXPECT_EQ(planned["benchmark_table"]["path"], beside.string());
  EXPECT_TRUE(std::filesystem::is_regular_file(beside));
}

// run.precision and --precision: the plan's choice (from a benchmark table in
// which the float kernel is 1.2x the fastest double one) is what `run`
// executes, the flag overrides the scene, and bad values are refused by name.
TEST(CommandLine, PlanAndRunHonourThePrecisionOfTheSceneOrTheFlag) {
  const auto dir = scratch("precision");
  std::filesystem::create_directories(dir);
  const auto table = dir / "benchmarks.csv";
  write_text(table,
             "mode,kernel,particles,phi,threads,particle_steps_per_s,ns_per_contact,speedup\n"
             "full_step,simd,108,0.5,1,5e7,,\nfull_step,simd-float,108,0.5,1,6e7,,\n");
  auto scene_with = [&](const std::string& precision) {
    const auto file = dir / (precision + ".toml");
    write_text(file,
               "name = \"p\"\n[particles]\ncount = 108\nvolume_fraction = 0.5\npacking_sweeps = 20\n"
               "[contact]\nstiffness = 1\nratio = 0.3\n[flow]\nshear_rate = 0.01\n"
               "[time]\ndt = 0.02\nsteps = 20\n[run]\nprecision = \"" +
                   precision + "\"\n");
    return file.string();
  };
  const std::string benchmarks = " --benchmarks " + table.string();
  auto planned = [&](const std::string& arguments) {
    const Outcome outcome = run("plan " + arguments + benchmarks + " --json");
    EXPECT_EQ(outcome.status, 0) << outcome.output;
    return outcome.status == 0 ? nlohmann::json::parse(outcome.output) : nlohmann::json{};
  };
  const auto automatic = planned(scene_with("auto"));
  EXPECT_EQ(automatic["kernel"]["name"], "simd-float");
  EXPECT_EQ(automatic["precision"]["name"], "float");
  EXPECT_EQ(automatic["precision"]["requested"], "auto");
  EXPECT_NE(automatic["precision"]["why"].get<std::string>().find("auto: float"), std::string::npos);
  EXPECT_EQ(planned(scene_with("double"))["kernel"]["name"], "simd");
  EXPECT_EQ(planned(scene_with("auto") + " --precision double")["kernel"]["name"], "simd");
  EXPECT_EQ(planned(scene_with("double") + " --precision float")["kernel"]["name"], "simd-float");
  EXPECT_EQ(planned(scene_with("float") + " --kernel simd")["kernel"]["name"], "simd");

  // run executes the plan: the kernel it ran is the one planned, in its precision.
  for (const auto& [arguments, kernel] :
       {std::pair{scene_with("auto"), "simd-float"}, std::pair{scene_with("auto") + " --precision double", "simd"}}) {
    const auto out = dir / "out";
    std::filesystem::remove_all(out);
    const Outcome outcome = run("run " + arguments + benchmarks + " --quiet --json --out " + out.string());
    ASSERT_EQ(outcome.status, 0) << outcome.output;
    const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
    EXPECT_EQ(summary["parameters"]["kernel"], kernel) << arguments;
    EXPECT_EQ(summary["provenance"]["plan"]["kernel"]["name"], kernel) << arguments;
  }

  const Outcome bad_key = run("run " + scene_with("half") + benchmarks + " --out " + (dir / "bad").string());
  EXPECT_EQ(bad_key.status, 2) << bad_key.output;
  EXPECT_NE(bad_key.output.find("run.precision = \"half\" is not allowed: it must be one of double, float, auto"),
            std::string::npos)
      << bad_key.output;
  const Outcome bad_flag = run("plan " + scene_with("auto") + " --precision half");
  EXPECT_NE(bad_flag.status, 0) << bad_flag.output;
  EXPECT_NE(bad_flag.output.find("half not in {double,float,auto}"), std::string::npos) << bad_flag.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
  std::filesystem::remove_all(dir);
}

TEST(CommandLine, RunRejectsABadSceneAndWritesNothing) {
  const auto dir = scratch("bad-scene");
  std::filesystem::create_directories(dir);
  const auto file = dir / "bad.toml";
  std::FILE* f = std::fopen(file.c_str(), "w");
  std::fputs(
      "name = \"bad\"\n[particles]\ncount = 108\nvolume_fraction = 0.9\n[contact]\nstiffness = 1\nratio = 0.3\n"
      "[time]\ndt = 0.02\nsteps = 10\n",
      f);
  std::fclose(f);
  const Outcome outcome = run("run " + file.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(outcome.status, 2) << outcome.output;
  EXPECT_NE(outcome.output.find("bad.toml: volume fraction phi = 0.9 is out of range"), std::string::npos)
      << outcome.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shearbench

namespace shearbench {
namespace {

// `kernels --json`: every registered kernel in display order with every fact
// of its registration (what scripts read instead of their own lists).
TEST(CommandLine, KernelsJsonStatesEveryRegisteredKernelsFacts) {
  const Outcome outcome = run("kernels --json");
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  const auto json = nlohmann::json::parse(outcome.output)["kernels"];
  const auto registry = registered_kernels();
  ASSERT_EQ(json.size(), registry.size()) << outcome.output;
  for (std::size_t i = 0; i < registry.size(); ++i) {
    const KernelInfo& k = registry[i];
    const auto& j = json[i];
    SCOPED_TRACE(std::string(k.name));
    EXPECT_EQ(j["name"], k.name);
    EXPECT_EQ(j["description"], k.description);
    EXPECT_EQ(j["max_threads"], k.max_threads);
    EXPECT_EQ(j["crosscheck_tolerance"].get<double>(), k.crosscheck_tolerance);
    EXPECT_EQ(j["precision"], k.precision);
    EXPECT_EQ(j["thread_invariant"], k.thread_invariant);
    if (k.precision_twin.empty()) {
      EXPECT_TRUE(j["precision_twin"].is_null()) << j;
    } else {
      EXPECT_EQ(j["precision_twin"], k.precision_twin);
    }
    EXPECT_EQ(j["display_order"], k.display_order);
    std::vector<std::string> schemes;
    for (const NamedScheme& s : kContactSchemes) {
      if (implements(k, s.scheme)) schemes.emplace_back(s.name);
    }
    EXPECT_EQ(j["schemes"].get<std::vector<std::string>>(), schemes);
  }
  // The plain listing, one kernel a line, in the same order.
  const Outcome plain = run("kernels");
  ASSERT_EQ(plain.status, 0) << plain.output;
  std::size_t at = 0;
  for (const KernelInfo& k : registry) {
    const std::size_t line = plain.output.find(std::string(k.name) + " ", at);
    ASSERT_NE(line, std::string::npos) << k.name << " in order in\n" << plain.output;
    at = line + k.name.size();
  }
}

TEST(CommandLine, CrosscheckPrintsEveryKernelAndPasses) {
  const Outcome outcome = run("crosscheck --n 500 --phi 0.5 --prepare 100");
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  for (const KernelInfo& info : registered_kernels()) {
    if (info.name != "oracle") {
      EXPECT_NE(outcome.output.find(std::string(info.name)), std::string::npos) << info.name;
    }
  }
  EXPECT_EQ(outcome.output.find("EXCEEDS"), std::string::npos) << outcome.output;
}

// Integers are decimal everywhere: a leading zero is not octal (CLI11 would
// read "0256" as 174 and "010" as 8).
TEST(IntegerOptions, ALeadingZeroIsDecimal) {
  const Outcome outcome =
      run("shear --n 040 --phi 0.2 --steps 0020 --sample-every 010 --seed 010 --packing-sweeps 010 --dump-every 00 "
          "--json --quiet");
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  const auto json = nlohmann::json::parse(outcome.output);
  EXPECT_EQ(json["parameters"]["n"], 40);
  EXPECT_EQ(json["parameters"]["steps"], 20);
  EXPECT_EQ(json["parameters"]["sample_every"], 10);
  EXPECT_EQ(json["parameters"]["seed"], 10);
  EXPECT_EQ(json["parameters"]["packing_sweeps"], 10);
}

// The largest value of a documented range is accepted as itself (CLI11's own
// conversion refused 2^64 - 1 as "-1").
TEST(IntegerOptions, TheTopOfTheRangeIsAccepted) {
  const Outcome outcome =
      run("shear --n 32 --phi 0.3 --steps 20 --packing-sweeps 10 --checkpoint-every "
          "18446744073709551615 --seed 18446744073709551615 --json --quiet");
  ASSERT_EQ(outcome.status, 0) << outcome.output;
  EXPECT_EQ(nlohmann::json::parse(outcome.output)["parameters"]["seed"].get<std::uint64_t>(),
            std::numeric_limits<std::uint64_t>::max());
}

// Every integer option of every command goes through the one decimal
// validator (integer_option.hpp), whose range its help shows after the type
// ("UINT:INT in [lo, hi]"); a bare INT or UINT is an option CLI11 converts
// itself, with base detection and wrap-around.
TEST(IntegerOptions, EveryIntegerOptionOfEveryCommandHasTheDecimalValidator) {
  const Outcome top = run("--help");
  ASSERT_EQ(top.status, 0) << top.output;
  const std::size_t at = top.output.find("Subcommands:");
  ASSERT_NE(at, std::string::npos) << top.output;
  std::vector<std::string> commands;
  std::istringstream lines(top.output.substr(at));
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string word;
    if (words >> word) commands.push_back(word);
  }
  ASSERT_GE(commands.size(), 10u) << top.output;
  const std::regex option_line(R"(^\s+-)");
  const std::regex bare_integer(R"(\s(U?INT)(=\S*)?(\s{2,}|$))");
  int integer_options = 0;
  for (const std::string& command : commands) {
    const Outcome help = run(command + " --help");
    ASSERT_EQ(help.status, 0) << command << "\n" << help.output;
    std::istringstream text(help.output);
    while (std::getline(text, line)) {
      if (!std::regex_search(line, option_line)) continue;
      EXPECT_FALSE(std::regex_search(line, bare_integer)) << command << ": " << line;
      integer_options += line.find("INT in [") != std::string::npos ? 1 : 0;
    }
  }
  EXPECT_GE(integer_options, 20) << "the integer options found";
}

// A tiny study (two points, N = 32, the oracle) as a file.
std::string tiny_study(const std::string& dt) {
  return "name = \"tiny\"\nkind = \"shear\"\n[particles]\ncount = 32\nvolume_fraction = 0.3\npacking_sweeps = 50\n"
         "[contact]\nmodel = \"series\"\nstiffness = 1.0\nrestitution = 0.8\n[flow]\nshear_rate = 1e-2\n[time]\ndt = " +
         dt +
         "\nsteps = 100\n[sampling]\nprofile_bins = 4\n[run]\nkernel = \"oracle\"\noutput = \"unused\"\n"
         "[study]\nvolume_fractions = [0.3]\nshear_rates = [0.02, 0.05]\nstrain = 0.2\nwindow_strain = 0.1\n";
}

// A CSV table without one of its columns (by its header name).
std::string without_column(const std::string& csv, const std::string& name) {
  std::istringstream lines(csv);
  std::string line, result;
  std::ptrdiff_t drop = -1;
  while (std::getline(lines, line)) {
    std::vector<std::string> fields;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) fields.push_back(cell);
    if (drop < 0) drop = std::find(fields.begin(), fields.end(), name) - fields.begin();
    if (drop < static_cast<std::ptrdiff_t>(fields.size())) fields.erase(fields.begin() + drop);
    for (std::size_t k = 0; k < fields.size(); ++k) result += (k ? "," : "") + fields[k];
    result += "\n";
  }
  return result;
}

// A changed study never keeps the old results: run, change dt, run again:
// refused naming the point, the key and both values, nothing rewritten. A
// damaged summary is named, kept aside and its point recomputed; the other
// points stay done.
TEST(CommandLine, AChangedStudyIsRefusedAndADamagedPointIsRecomputed) {
  const auto dir = scratch("study");
  std::filesystem::create_directories(dir);
  const auto study = dir / "study.toml";
  const auto out = dir / "S";
  write_text(study, tiny_study("0.02"));
  const std::string command = "rheology " + study.string() + " --out " + out.string() + " --quiet";
  ASSERT_EQ(run(command).status, 0);
  const std::string table = read_text(out / "points.csv");
  write_text(study, tiny_study("0.01"));
  const Outcome changed = run(command);
  EXPECT_EQ(changed.status, 2) << changed.output;
  EXPECT_NE(changed.output.find("records another scene than the study now gives: dt = 0.02 (now 0.01)"),
            std::string::npos)
      << changed.output;
  EXPECT_NE(read_text(out / "study.toml").find("dt = 0.02"), std::string::npos);
  EXPECT_EQ(read_text(out / "points.csv"), table);

  write_text(study, tiny_study("0.02"));
  const auto damaged = out / "phi0.3-e0.8-g0.02-s1" / "summary.json";
  write_text(damaged, "garbage");
  const Outcome listed = run("rheology " + study.string() + " --out " + out.string() + " --list");
  EXPECT_EQ(listed.status, 0) << listed.output;
  EXPECT_NE(listed.output.find("1 to do"), std::string::npos) << listed.output;
  EXPECT_NE(listed.output.find(damaged.string() + " does not parse as JSON"), std::string::npos) << listed.output;
  const Outcome again = run("rheology " + study.string() + " --out " + out.string());
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find(damaged.string() + " does not parse as JSON"), std::string::npos) << again.output;
  EXPECT_EQ(read_text(damaged.string() + ".damaged"), "garbage");
  // The same table but for the recomputed point's wall time.
  EXPECT_EQ(without_column(read_text(out / "points.csv"), "wall_seconds"), without_column(table, "wall_seconds"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shearbench
