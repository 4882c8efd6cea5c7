// Rheology studies (shearbench/runs/rheology_study.hpp, shearbench/runs/rheology_point.hpp): the
// grid a study file spans, the refusals of bad study files, a point that is
// stopped mid-run and resumed ending bit for bit as an uninterrupted one, and
// the builds that computed a point recorded in its summary, in order.

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <shearbench/build_info/git_revision.hpp>
#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/runs/rheology_point.hpp>
#include <shearbench/runs/rheology_study.hpp>

namespace shearbench {
namespace {

std::string study_text(const std::string& study_table, const std::string& kernel_line = "kernel = \"oracle\"") {
  return "name = \"tiny\"\nkind = \"shear\"\n"
         "[particles]\ncount = 32\nvolume_fraction = 0.3\npacking_sweeps = 50\n"
         "[contact]\nmodel = \"series\"\nstiffness = 1.0\nrestitution = 0.8\n"
         "[flow]\nshear_rate = 1e-2\n"
         "[time]\ndt = 0.02\nsteps = 100\n"
         "[sampling]\nprofile_bins = 4\n"
         "[run]\n" +
         kernel_line + "\noutput = \"unused\"\n" + study_table;
}

const std::string kGrid =
    "[study]\nvolume_fractions = [0.3, 0.4]\nrestitutions = [0.8, 0.6]\nshear_rates = [0.02, 0.05]\n"
    "seeds = [1, 2, 3]\nstrain = 0.4\nsample_strain = 0.01\nwindow_strain = 0.1\nsnapshots = 4\n";

std::string refusal(const std::string& text) {
  try {
    (void)parse_rheology_study(text, "tiny.toml");
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "accepted";
}

// A study is a scene file, so its contact.scheme is every point's scheme.
TEST(RheologyStudy, EveryPointRunsTheScenesContactScheme) {
  std::string text = study_text(kGrid);
  const std::string restitution = "restitution = 0.8\n";
  text.replace(text.find(restitution), restitution.size(), restitution + "scheme = \"exp-event\"\n");
  const RheologyStudy study = parse_rheology_study(text, "tiny.toml");
  ASSERT_FALSE(study.points.empty());
  for (const RheologyPoint& p : study.points) EXPECT_EQ(p.scene->scheme, parse_contact_scheme("exp-event")) << p.id;
  // Without the key, the plain scheme.
  EXPECT_EQ(parse_rheology_study(study_text(kGrid), "tiny.toml").points.front().scene->scheme, kPlainScheme);
}

TEST(RheologyStudy, TheGridIsTheProductOfItsAxesWithStepsFromTheStrainBudget) {
  const RheologyStudy study = parse_rheology_study(study_text(kGrid), "tiny.toml");
  ASSERT_EQ(study.points.size(), 2u * 2u * 2u * 3u);
  const RheologyPoint& p = study.points.front();
  EXPECT_EQ(p.id, "phi0.3-e0.8-g0.02-s1");
  EXPECT_EQ(p.scene->steps, 1000u);       // 0.4 / (0.02 x 0.02)
  EXPECT_EQ(p.scene->sample_every, 25u);  // 0.01 / 4e-4
  EXPECT_EQ(p.window_steps, 250u);
  EXPECT_EQ(p.snapshot_every, 62u);
  EXPECT_EQ(p.scene->warmup_steps, 0u);
  // e = 0.8 through the analytic curve: T_n/T_r = sqrt(m K)/R.
  EXPECT_NEAR(1.0 / p.scene->law.dashpot, reference::series_ratio_for_restitution(0.8), 1e-15);
  EXPECT_EQ(study.points.back().id, "phi0.4-e0.6-g0.05-s3");
}

TEST(RheologyStudy, EveryPointStartsFromTheScenesInitialState) {
  EXPECT_EQ(parse_rheology_study(study_text(kGrid), "tiny.toml").points.front().scene->initial, InitialState::fcc);
  std::string text = study_text(kGrid);
  text.replace(text.find("packing_sweeps = 50"), 19, "initial = \"random\"");
  const RheologyStudy study = parse_rheology_study(text, "tiny.toml");
  for (const RheologyPoint& p : study.points) EXPECT_EQ(p.scene->initial, InitialState::random) << p.id;
  text.replace(text.find("\"random\""), 8, "\"gas\"");
  // Line 6 of the file: the study reports the scene part at the file's own lines.
  EXPECT_NE(refusal(text).find("tiny.toml:6:11: particles.initial = \"gas\" is not allowed"), std::string::npos)
      << refusal(text);
}

TEST(RheologyStudy, BadStudyFilesAreRefusedNamingTheKeyAndTheRange) {
  EXPECT_NE(refusal(study_text("")).find("missing table [study]"), std::string::npos);
  EXPECT_NE(refusal(study_text(kGrid, "")).find("run.kernel"), std::string::npos);
  EXPECT_NE(refusal(study_text("[study]\nvolume_fractions = [0.3]\nshear_rates = [0.01]\n")).find("study.strain"),
            std::string::npos);
  EXPECT_NE(
      refusal(study_text("[study]\nvolume_fractions = [0.3]\nshear_rates = [0.0]\nstrain = 1\n")).find("non-zero"),
      std::string::npos);
  EXPECT_NE(refusal(study_text("[study]\nvolume_fractions = [0.3]\nshear_rates = [0.01]\nstrain = 1\nspeed = 2\n"))
                .find("unknown key 'study.speed'"),
            std::string::npos);
  EXPECT_NE(refusal(study_text("[study]\nvolume_fractions = [0.3]\nrestitutions = [1.2]\nshear_rates = [0.01]\n"
                               "strain = 1\n"))
                .find("(0, 1)"),
            std::string::npos);
  // A grid point that the scene validation refuses is named.
  EXPECT_NE(
      refusal(study_text("[study]\nvolume_fractions = [0.3, 0.9]\nshear_rates = [0.01]\nstrain = 1\n")).find("phi0.9"),
      std::string::npos);
  // Broken TOML inside [study] is reported at the file's own line.
  EXPECT_NE(refusal(study_text("[study]\nvolume_fractions = [0.3\n")).find("tiny.toml:2"), std::string::npos);
}

// time_steps, schemes and kernels span more of the grid: each point gets its
// own dt (with steps and sampling from the strain budget), scheme and pinned
// kernel, and an id suffix only for the axes that list more than one value.
TEST(RheologyStudy, TimeStepsSchemesAndKernelsSpanTheGridWithSuffixesOnlyForListedAxes) {
  const std::string axes =
      "[study]\nvolume_fractions = [0.3]\nshear_rates = [0.02]\nseeds = [1, 2]\nstrain = 0.4\nwindow_strain = 0.1\n"
      "time_steps = [0.04, 0.02]\nschemes = [\"exp-touch\", \"exp-event\"]\nkernels = [\"soa\", \"simd-float\"]\n";
  const RheologyStudy study = parse_rheology_study(study_text(axes), "tiny.toml");
  ASSERT_EQ(study.points.size(), 2u * 2u * 2u * 2u);
  const RheologyPoint& first = study.points.front();
  EXPECT_EQ(first.id, "phi0.3-e0.8-g0.02-s1-dt0.04-exp-touch-soa");
  EXPECT_EQ(first.scene->dt, 0.04);
  EXPECT_EQ(first.scene->steps, 500u);  // 0.4 / (0.02 x 0.04)
  EXPECT_EQ(first.scene->kernel, "soa");
  EXPECT_EQ(first.scene->scheme, kPlainScheme);
  const RheologyPoint& last = study.points.back();
  EXPECT_EQ(last.id, "phi0.3-e0.8-g0.02-s2-dt0.02-exp-event-simd-float");
  EXPECT_EQ(last.scene->dt, 0.02);
  EXPECT_EQ(last.scene->steps, 1000u);
  EXPECT_EQ(last.scene->kernel, "simd-float");
  EXPECT_EQ(last.scene->scheme, parse_contact_scheme("exp-event"));

  // One value per axis: no suffix, the value still applied; study.kernels
  // stands in for run.kernel.
  const RheologyStudy single =
      parse_rheology_study(study_text("[study]\nvolume_fractions = [0.3]\nshear_rates = [0.02]\nstrain = "
                                      "0.4\nwindow_strain = 0.1\ntime_steps = [0.01]\n"
                                      "schemes = [\"exp-event\"]\nkernels = [\"simd\"]\n",
                                      ""),
                           "tiny.toml");
  ASSERT_EQ(single.points.size(), 1u);
  EXPECT_EQ(single.points[0].id, "phi0.3-e0.8-g0.02-s1");
  EXPECT_EQ(single.points[0].scene->dt, 0.01);
  EXPECT_EQ(single.points[0].scene->kernel, "simd");
  EXPECT_EQ(single.points[0].scene->scheme, parse_contact_scheme("exp-event"));
}

TEST(RheologyStudy, BadTimeStepsSchemesAndKernelsAreRefusedNamingTheValueAndTheAllowed) {
  const std::string base =
      "[study]\nvolume_fractions = [0.3]\nshear_rates = [0.02]\nstrain = 0.4\nwindow_strain = 0.1\n";
  const std::string scheme = refusal(study_text(base + "schemes = [\"exp-touch\", \"rk4\"]\n"));
  EXPECT_NE(scheme.find("tiny.toml: study.schemes = \"rk4\" is unknown"), std::string::npos) << scheme;
  EXPECT_NE(scheme.find("exp-event"), std::string::npos) << scheme;
  const std::string kernel = refusal(study_text(base + "kernels = [\"gpu\"]\n"));
  EXPECT_NE(kernel.find("study.kernels = \"gpu\" is unknown"), std::string::npos) << kernel;
  EXPECT_NE(kernel.find("simd-float"), std::string::npos) << kernel;
  EXPECT_NE(refusal(study_text(base + "kernels = [1]\n")).find("not a string"), std::string::npos);
  EXPECT_NE(refusal(study_text(base + "schemes = []\n")).find("non-empty"), std::string::npos);
  EXPECT_NE(refusal(study_text(base + "time_steps = [0.02, -0.01]\n")).find("study.time_steps = -0.01"),
            std::string::npos);
  // Every point still goes through validate(): a step past the stability
  // limit is refused by point (every kernel now implements every scheme, so a
  // scheme a kernel lacks can no longer be shown here).
  const std::string unstable = refusal(study_text(base + "time_steps = [0.02, 1.5]\n"));
  EXPECT_NE(unstable.find("point phi0.3-e0.8-g0.02-s1-dt1.5"), std::string::npos) << unstable;
  // Without run.kernel and without study.kernels the study is refused.
  EXPECT_NE(refusal(study_text(base, "")).find("run.kernel"), std::string::npos);
}

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The summary without the cost block, which holds wall times.
// A point's summary without what a resumed run cannot share with a straight
// one: its cost, and of the run's own summary the timings, the invocation's
// counts and what is unknown after a resume (the packing's acceptance).
std::string analysis_text(const std::filesystem::path& folder) {
  nlohmann::json summary = nlohmann::json::parse(file_text(folder / "summary.json"));
  summary.erase("cost");
  const nlohmann::json run = summary.at("run");
  summary.erase("run");
  for (const char* kept : {"parameters", "stress", "effective_viscosity_C2", "mean_contacts_per_particle",
                           "averaged_samples", "velocity_profile", "segments"}) {
    summary["run"][kept] = run.at(kept);
  }
  return summary.dump(2);
}

TEST(RheologyPoint, AStoppedAndResumedPointEndsBitForBitAsAnUninterruptedOne) {
  const RheologyStudy study = parse_rheology_study(study_text(kGrid), "tiny.toml");
  const RheologyPoint& point = study.points.front();
  const std::filesystem::path base =
      std::filesystem::path(::testing::TempDir()) / ("shearbench-rheology-" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  const PointRunInfo whole = run_rheology_point(point, base / "whole");
  ASSERT_TRUE(whole.finished);
  EXPECT_TRUE(rheology_point_status(base / "whole", point).done);

  // Stop after the second window (the progress callback sets the flag; the run
  // stops at the next step boundary and checkpoints there, mid-window).
  std::atomic<bool> stop{false};
  int windows = 0;
  const PointRunInfo first = run_rheology_point(point, base / "parts", &stop, [&](double) {
    if (++windows == 2) stop = true;
  });
  ASSERT_FALSE(first.finished);
  EXPECT_FALSE(rheology_point_status(base / "parts", point).done);
  EXPECT_LT(first.steps_taken, point.scene->steps);
  const PointRunInfo second = run_rheology_point(point, base / "parts");
  ASSERT_TRUE(second.finished);
  EXPECT_EQ(first.steps_taken + second.steps_taken, point.scene->steps);
  for (const char* name : {"stress_series.csv", "velocity_profile.csv", "profiles.csv", "order.csv"}) {
    EXPECT_EQ(file_text(base / "whole" / name), file_text(base / "parts" / name)) << name;
  }
  EXPECT_EQ(analysis_text(base / "whole"), analysis_text(base / "parts"));
  std::filesystem::remove_all(base);
}

nlohmann::json json_file(const std::filesystem::path& path) { return nlohmann::json::parse(file_text(path)); }

// A fresh scratch folder for one test, removed first if a run left it.
std::filesystem::path fresh_folder(const std::string& name) {
  const std::filesystem::path folder =
      std::filesystem::path(::testing::TempDir()) / ("shearbench-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(folder);
  return folder;
}

// The study text with `from` replaced by `to` (a key of the scene changed).
std::string changed_study(const std::string& from, const std::string& to) {
  std::string text = study_text(kGrid);
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("no '" + from + "' in the study text");
  return text.replace(at, from.size(), to);
}

// What rheology_point_status says of a point whose summary records another
// scene: the refusal's text, or "done" / "to do".
std::string status_of_changed(const std::filesystem::path& folder, const std::string& from, const std::string& to) {
  const RheologyStudy changed = parse_rheology_study(changed_study(from, to), "tiny.toml");
  try {
    return rheology_point_status(folder, changed.points.front()).done ? "done" : "to do";
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
}

TEST(RheologyPoint, ItIsDoneOnlyForTheSceneItsSummaryRecords) {
  const RheologyPoint point = parse_rheology_study(study_text(kGrid), "tiny.toml").points.front();
  const std::filesystem::path folder = fresh_folder("changed");
  EXPECT_FALSE(rheology_point_status(folder, point).done);  // not run
  ASSERT_TRUE(run_rheology_point(point, folder).finished);
  ASSERT_TRUE(rheology_point_status(folder, point).done);
  // Each changed key is named with both values (the same point id throughout).
  const std::string dt = status_of_changed(folder, "dt = 0.02", "dt = 0.01");
  EXPECT_NE(dt.find("point " + point.id), std::string::npos) << dt;
  EXPECT_NE(dt.find("records another scene than the study now gives: dt = 0.02 (now 0.01)"), std::string::npos) << dt;
  EXPECT_NE(
      status_of_changed(folder, "kernel = \"oracle\"", "kernel = \"aos\"").find("kernel = \"oracle\" (now \"aos\")"),
      std::string::npos);
  EXPECT_NE(status_of_changed(folder, "restitution = 0.8\n", "restitution = 0.8\nscheme = \"exp-event\"\n")
                .find("scheme = \"exp-touch\" (now \"exp-event\")"),
            std::string::npos);
  EXPECT_NE(
      status_of_changed(folder, "packing_sweeps = 50", "packing_sweeps = 60").find("packing_sweeps = 50 (now 60)"),
      std::string::npos);
  EXPECT_NE(status_of_changed(folder, "count = 32", "count = 36").find("n = 32 (now 36)"), std::string::npos);
  EXPECT_NE(status_of_changed(folder, "strain = 0.4", "strain = 0.5").find("strain = 0.4 (now 0.5)"),
            std::string::npos);
  // The thread count changes no result: still done.
  EXPECT_EQ(status_of_changed(folder, "kernel = \"oracle\"", "kernel = \"oracle\"\nthreads = 1"), "done");
  std::filesystem::remove_all(folder);
}

TEST(RheologyPoint, ADamagedSummaryIsNamedAndItsPointRecomputedFromTheCheckpoint) {
  const RheologyPoint point = parse_rheology_study(study_text(kGrid), "tiny.toml").points.front();
  const std::filesystem::path folder = fresh_folder("damaged");
  ASSERT_TRUE(run_rheology_point(point, folder).finished);
  const std::filesystem::path summary = folder / "summary.json";
  const std::string good = file_text(summary);
  const std::string analysis = analysis_text(folder);
  const auto damage_of = [&](const std::string& text) {
    std::filesystem::remove_all(summary);
    std::ofstream(summary) << text;
    const PointStatus status = rheology_point_status(folder, point);
    EXPECT_FALSE(status.done) << text;
    return status.damage;
  };
  EXPECT_NE(damage_of("garbage").find(summary.string() + " does not parse as JSON"), std::string::npos);
  EXPECT_NE(damage_of("").find("does not parse as JSON"), std::string::npos);
  EXPECT_NE(damage_of("{}").find("is not point " + point.id + "'s"), std::string::npos);
  EXPECT_NE(damage_of("[1]").find("is not a JSON object"), std::string::npos);
  nlohmann::json wrong_type = nlohmann::json::parse(good);
  wrong_type["parameters"]["phi"] = "abc";
  EXPECT_NE(damage_of(wrong_type.dump()).find("records parameters.phi = \"abc\", not a number"), std::string::npos);
  nlohmann::json no_stress = nlohmann::json::parse(good);
  no_stress.erase("stress");
  EXPECT_NE(damage_of(no_stress.dump()).find("lacks \"stress\""), std::string::npos);
  std::filesystem::remove_all(summary);
  std::filesystem::create_directory(summary);
  EXPECT_NE(rheology_point_status(folder, point).damage.find("is not a file"), std::string::npos);
  // Recomputed from its checkpoint (at the run's end): the same analysis.
  std::filesystem::remove_all(summary);
  const PointRunInfo again = run_rheology_point(point, folder);
  ASSERT_TRUE(again.finished);
  EXPECT_EQ(again.steps_taken, 0u);
  EXPECT_TRUE(rheology_point_status(folder, point).done);
  EXPECT_EQ(analysis_text(folder), analysis);
  std::filesystem::remove_all(folder);
}

TEST(RheologyPoint, ItsSummaryNamesEveryBuildThatRanPartOfItInOrder) {
  const RheologyStudy study = parse_rheology_study(study_text(kGrid), "tiny.toml");
  const RheologyPoint& point = study.points.front();
  const std::filesystem::path base =
      std::filesystem::path(::testing::TempDir()) / ("shearbench-provenance-" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  const nlohmann::json this_build = {{"version", SHEARBENCH_VERSION}, {"git_revision", git_revision()}};

  // Run whole by one build, or stopped and resumed by the same build: that build, once.
  ASSERT_TRUE(run_rheology_point(point, base / "whole").finished);
  const nlohmann::json whole = json_file(base / "whole" / "summary.json")["provenance"];
  EXPECT_EQ(whole["version"], SHEARBENCH_VERSION);
  EXPECT_EQ(whole["git_revision"], git_revision());
  EXPECT_EQ(whole["builds"], nlohmann::json::array({this_build}));

  // Stopped, and the sidecar's record of the first call rewritten as an older
  // build's: the resume by this build lists the older one first, then this one.
  std::atomic<bool> stop{false};
  int windows = 0;
  ASSERT_FALSE(run_rheology_point(point, base / "older", &stop, [&](double) {
                 if (++windows == 2) stop = true;
               }).finished);
  const std::filesystem::path sidecar = base / "older" / "windows.json";
  nlohmann::json record = json_file(sidecar);
  ASSERT_EQ(record["builds"].size(), 1u);
  const nlohmann::json older = {{"version", "0.0.1"}, {"git_revision", "0123456789ab"}};
  record["builds"][0] = older;
  std::ofstream(sidecar) << record.dump();
  ASSERT_TRUE(run_rheology_point(point, base / "older").finished);
  const nlohmann::json resumed = json_file(base / "older" / "summary.json")["provenance"];
  EXPECT_EQ(resumed["git_revision"], git_revision());
  EXPECT_EQ(resumed["builds"], nlohmann::json::array({older, this_build}));

  // A sidecar written before builds were recorded: its calls' builds are unknown, said so.
  windows = 0;
  stop = false;
  ASSERT_FALSE(run_rheology_point(point, base / "before", &stop, [&](double) {
                 if (++windows == 2) stop = true;
               }).finished);
  record = json_file(base / "before" / "windows.json");
  record.erase("builds");
  std::ofstream(base / "before" / "windows.json") << record.dump();
  ASSERT_TRUE(run_rheology_point(point, base / "before").finished);
  const nlohmann::json unknown = {{"version", "unknown"}, {"git_revision", "unknown"}};
  EXPECT_EQ(json_file(base / "before" / "summary.json")["provenance"]["builds"],
            nlohmann::json::array({unknown, this_build}));
  std::filesystem::remove_all(base);
}

}  // namespace
}  // namespace shearbench
