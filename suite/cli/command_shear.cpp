// `shearbench shear`: one sheared periodic box.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <shearbench/io/atomic_file.hpp>
#include <shearbench/io/program_location.hpp>
#include <shearbench/io/validate.hpp>
#include <shearbench/harness/collision.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/formats/scene_file.hpp>
#include <shearbench/runs/plan.hpp>
#include <shearbench/runs/run_driver.hpp>

#include "benchmark_table_option.hpp"
#include "commands.hpp"
#include "integer_option.hpp"
#include "scene_options.hpp"

namespace shearbench::cli {

void add_shear_command(CLI::App& app) {
  struct Options {
    ShearSceneOptions box;
    std::optional<std::string> kernel;  // empty: the planner's choice
    std::optional<int> threads;
    std::optional<std::string> benchmarks;  // absent: found as find_benchmark_table says
    std::optional<std::string> out;         // absent: no files; present: never empty
    std::string checkpoint;
    std::uint64_t checkpoint_every = 10000;
    std::uint64_t dump_every = 0;
    bool json = false;
    bool quiet = false;
    bool no_stability_check = false;
  };
  auto options = std::make_shared<Options>();
  ShearScene& scene = options->box.scene;
  auto* command = app.add_subcommand("shear", "Run a sheared periodic box (Lees-Edwards) and report mean stresses");
  add_shear_scene_options(*command, options->box,
                          kBoxOptions | kModelOption | kSchemeOption | kShearRateOption | kTimeStepOption |
                              kLengthOptions | kPackingOptions);
  command->add_option("--warmup", scene.warmup_steps, "Steps before averaging starts")
      ->transform(integer_in("warm-up steps", 0))
      ->capture_default_str();
  command->add_option("--kernel", options->kernel,
                      "Contact kernel (see `shearbench kernels`); default: the planner's choice from the "
                      "benchmark table (as `shearbench plan`, --benchmarks), in double precision");
  add_benchmarks_option(*command, options->benchmarks);
  command->add_option("--threads", options->threads, "OpenMP threads; default: the planner's choice")
      ->transform(int_in("threads", 1));
  command->add_option("--out", options->out,
                      "Write stress_series.csv, velocity_profile.csv, summary.json and scene.toml (the run as a scene "
                      "file, for `shearbench run`) here");
  command->add_option("--checkpoint", options->checkpoint,
                      "Checkpoint file: resumed from when it exists, written every --checkpoint-every steps, at "
                      "the end, and on SIGINT/SIGTERM (then the run stops with status 130)");
  command->add_option("--checkpoint-every", options->checkpoint_every, "Steps between checkpoints")
      ->transform(integer_in("checkpoint interval", 1))
      ->capture_default_str();
  add_dump_option(*command, options->dump_every);
  command->add_flag("--no-stability-check", options->no_stability_check,
                    "Run a dt at or above the leapfrog stability limit (to watch it blow up)");
  command->add_flag("--json", options->json, "Print one JSON object with the parameters and the results");
  command->add_flag("--quiet", options->quiet, "No progress display");
  command->callback([options] {
    ShearScene s = options->box.with_law();
    s.stability_check = !options->no_stability_check;
    // The kernel and threads asked for, or the planner's choice (shearbench/runs/plan.hpp)
    // among the double-precision kernels, from the measured benchmarks; then
    // the whole scene is checked, once.
    Scene planned;
    planned.kind = SceneKind::shear;
    planned.shear = s;
    planned.precision = "double";
    const bool planned_kernel = !options->kernel || !options->threads;
    const BenchmarkTable table =
        planned_kernel ? find_benchmark_table(benchmark_table_flag(options->benchmarks), program_directory())
                       : BenchmarkTable{};
    const Plan plan =
        make_plan_from_table(planned, table, {options->kernel, options->threads, available_threads(), std::nullopt});
    s.kernel = plan.kernel;
    s.threads = plan.threads;
    const CheckedShearScene checked = validate(s);
    if (!options->kernel && !options->quiet && !options->json) {
      fmt::print(stderr, "shearbench: kernel {} on {} thread(s), the planner's choice: {} ({})\n", plan.kernel,
                 plan.threads, plan.kernel_reason, describe_benchmark_table(plan));
    }
    if (!options->quiet) {
      for (const std::string& warning : shear_regime_warnings(s))
        fmt::print(stderr, "shearbench: warning: {}\n", warning);
    }
    RunRequest execution;
    if (options->out) require_output_path("--out", *options->out);
    execution.out = options->out.value_or(std::string());
    execution.checkpoint = options->checkpoint;
    execution.checkpoint_every = options->checkpoint_every;
    execution.dump_every = options->dump_every;
    execution.progress = !options->quiet;
    // The scene as a file, so that `shearbench run DIR/scene.toml` repeats the run.
    if (!execution.out.empty()) {
      try {
        execution.extra_files.emplace_back("scene.toml", shear_scene_file(s, "shear", options->dump_every));
      } catch (const std::invalid_argument& error) {
        if (!options->quiet) fmt::print(stderr, "shearbench: warning: scene.toml is not written: {}\n", error.what());
      }
    }
    const RunOutcome outcome = run_into_folder(checked, execution);
    if (outcome.status == RunStatus::interrupted) {
      fmt::print(stderr, "shearbench: {}\n", outcome.note);
      throw Interrupted{};
    }
    const nlohmann::json& summary = outcome.summary;
    if (options->json) {
      fmt::print("{}\n", summary.dump(2));
      return;
    }
    const auto& total = summary["stress"]["total"];
    fmt::print("N = {}, phi = {}, T_n/T_r = {}, gamma T_n = {}, {} steps with kernel {} on {} thread(s)\n", s.particles,
               s.volume_fraction, options->box.ratio, s.shear_rate, s.steps, s.kernel, s.threads);
    if (total.is_null()) {
      fmt::print("  sigma (tension positive): n/a (no averaged samples)\n  contacts per particle n/a, ");
    } else {
      fmt::print("  sigma (tension positive): xx {:.5g}  yy {:.5g}  zz {:.5g}  xz {:.5g}\n", total["xx"].get<double>(),
                 total["yy"].get<double>(), total["zz"].get<double>(), total["xz"].get<double>());
      fmt::print("  contacts per particle {:.4g}, ", summary["mean_contacts_per_particle"].get<double>());
    }
    fmt::print("{:.4g} particle-steps/s", summary["particle_steps_per_second"].get<double>());
    if (summary["resumed"].get<bool>()) {
      // The rate above covers the earlier invocations too; this one's own:
      const auto& rate = summary["invocation_particle_steps_per_second"];
      fmt::print(" over the whole run; this invocation {} steps, {}", summary["invocation_steps"].get<std::uint64_t>(),
                 rate.is_null() ? std::string("no rate") : fmt::format("{:.4g} particle-steps/s", rate.get<double>()));
    }
    fmt::print("\n");
    if (const auto serial = summary["invocation_serial_steps"].get<std::uint64_t>(); serial > 0) {
      // The adaptive team measured one thread faster for these steps.
      fmt::print(
          "  {} of this invocation's {} steps ran on one thread (the kernel's adaptive team measured the {} "
          "threads slower: a loaded machine, or a box too small to share)\n",
          serial, summary["invocation_steps"].get<std::uint64_t>(), s.threads);
    }
  });
}

}  // namespace shearbench::cli
