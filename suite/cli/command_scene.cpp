// `shearbench plan SCENE` and `shearbench run SCENE`: a scene file, the plan of
// what will be computed, and its execution into the scene's output folder.

#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/io/atomic_file.hpp>
#include <shearbench/io/program_location.hpp>
#include <shearbench/harness/collision.hpp>
#include <shearbench/formats/json_output.hpp>
#include <shearbench/formats/scene_file.hpp>
#include <shearbench/runs/plan.hpp>
#include <shearbench/runs/run_driver.hpp>

#include "benchmark_table_option.hpp"
#include "commands.hpp"
#include "integer_option.hpp"

namespace shearbench::cli {
namespace {

struct SceneOptions {
  std::string scene;
  std::optional<std::string> kernel;
  std::optional<int> threads;
  std::optional<std::string> precision;
  std::optional<std::uint64_t> steps;
  std::optional<std::string> out;
  std::optional<std::string> benchmarks;  // absent: found as find_benchmark_table says
  bool json = false;
  bool quiet = false;
};

void add_scene_options(CLI::App& command, SceneOptions& o) {
  command.add_option("scene", o.scene, "Scene file (TOML; see suite/scenes/README.md)")
      ->required()
      ->check(CLI::ExistingFile);
  command.add_option("--kernel", o.kernel, "Use this kernel instead of the planned one");
  command.add_option("--threads", o.threads, "Use this many threads instead of the planned number")
      ->transform(int_in("threads", 1));
  command
      .add_option("--precision", o.precision,
                  "Precision of the pair arithmetic instead of the scene's run.precision: double, float, or auto "
                  "(the planner chooses); with --kernel, that kernel's twin in this precision")
      ->check(CLI::IsMember({"double", "float", "auto"}));
  command
      .add_option("--steps", o.steps,
                  "Run this many steps instead of the scene's time.steps (the warm-up keeps its share)")
      ->transform(integer_in("steps", 1));
  add_benchmarks_option(command, o.benchmarks);
  command.add_flag("--json", o.json, "Print JSON");
}

struct PlannedScene {
  Scene scene;
  Plan plan;
  std::optional<CheckedShearScene> shear;  // a shear scene's, with the planned kernel and threads
};

// The scene file, its plan and, for a shear scene, the scene with the planned
// kernel and threads checked (once: `plan` refuses what `run` would).
PlannedScene scene_and_plan(const SceneOptions& o) {
  Scene scene = load_scene(o.scene);
  if (o.steps) {
    if (scene.kind == SceneKind::collision) throw std::invalid_argument("--steps does not apply to a collision scene");
    // Keep the warm-up's share of the run.
    const double share = static_cast<double>(scene.shear.warmup_steps) / static_cast<double>(scene.shear.steps);
    scene.shear.steps = *o.steps;
    scene.shear.warmup_steps = static_cast<std::uint64_t>(share * static_cast<double>(*o.steps));
  }
  // A table named by the flag or the environment must exist; without either,
  // a build without benchmarks.csv beside the program plans without
  // measurements, and the plan says so.
  const Plan plan =
      make_plan_from_table(scene, find_benchmark_table(benchmark_table_flag(o.benchmarks), program_directory()),
                           {o.kernel, o.threads, available_threads(), o.precision});
  scene.shear.kernel = scene.collision.kernel = plan.kernel;
  scene.shear.threads = plan.threads;
  std::optional<CheckedShearScene> shear;
  if (scene.kind == SceneKind::shear) shear = checked_shear_scene(scene);
  return {scene, plan, shear};
}

nlohmann::json plan_json(const Scene& scene, const Plan& plan) {
  return {
      {"scene", scene.name},
      {"kind", scene.kind == SceneKind::collision ? "collision" : "shear"},
      {"kernel",
       {{"name", plan.kernel},
        {"threads", plan.threads},
        {"why", plan.kernel_reason},
        {"chosen_among", plan.valid_kernels}}},
      {"benchmark_table",
       {{"path", plan.benchmark_table ? nlohmann::json(plan.benchmark_table->string()) : nlohmann::json(nullptr)},
        {"source", plan.benchmark_table_source}}},
      {"precision", {{"name", plan.precision}, {"requested", plan.precision_request}, {"why", plan.precision_reason}}},
      {"lees_edwards", {{"on", plan.lees_edwards}, {"why", plan.lees_edwards_reason}}},
      {"stress_sampling",
       {{"on", plan.stress_sampling}, {"every", plan.sample_every}, {"profile_bins", plan.profile_bins}}},
      {"time_step",
       {{"dt", plan.dt},
        {"contact_time", optional_json(plan.contact_time)},
        {"steps_per_contact", plan.steps_per_contact},
        {"stability_limit", plan.stability_limit},
        {"expected_coordination", plan.expected_coordination},
        {"units", "T_n"}}},
      {"expected_seconds_per_step", optional_json(plan.seconds_per_step)},
      {"memory", plan.memory ? nlohmann::json{{"estimated_bytes", plan.memory->total()},
                                              {"particles_bytes", plan.memory->particles},
                                              {"neighbour_lists_bytes", plan.memory->neighbours},
                                              {"cells_bytes", plan.memory->cells},
                                              {"samples_bytes", plan.memory->samples},
                                              {"machine_bytes", plan.machine_memory}}
                             : nlohmann::json(nullptr)},
      {"timing_source", plan.timing_reason},
      {"warnings", plan.warnings}};
}

void print_plan(const Scene& scene, const Plan& plan) {
  fmt::print("scene {} ({})\n", scene.name, scene.kind == SceneKind::collision ? "binary collision" : "shear box");
  fmt::print("  kernel     {} on {} thread(s): {}\n", plan.kernel, plan.threads, plan.kernel_reason);
  fmt::print("  measured   {}\n", describe_benchmark_table(plan));
  fmt::print("  precision  {}: {}\n", plan.precision, plan.precision_reason);
  fmt::print("  shear      Lees-Edwards {}: {}\n", plan.lees_edwards ? "on" : "off", plan.lees_edwards_reason);
  if (scene.kind == SceneKind::shear) {
    fmt::print("  sampling   {}\n", plan.stress_sampling
                                        ? fmt::format("stress every {} steps, velocity profile in {} bins",
                                                      plan.sample_every, plan.profile_bins)
                                        : std::string("off"));
  }
  fmt::print(
      "  time step  dt = {:.4g} T_n; binary contact {} = {:.1f} steps; stability limit {:.4g} T_n "
      "(z = {})\n",
      plan.dt, plan.contact_time ? fmt::format("T_c = {:.4g} T_n", *plan.contact_time) : "sticks; elastic T_c",
      plan.steps_per_contact, plan.stability_limit, plan.expected_coordination);
  fmt::print("  expected   {}\n",
             plan.seconds_per_step ? fmt::format("{:.3g} s per step ({})", *plan.seconds_per_step, plan.timing_reason)
                                   : plan.timing_reason);
  if (plan.memory) {
    fmt::print("  memory     {} estimated, of this machine's {:.3g} GiB\n", plan.memory->describe(),
               plan.machine_memory / (1024.0 * 1024.0 * 1024.0));
  }
  for (const auto& warning : plan.warnings) fmt::print("  warning    {}\n", warning);
}

}  // namespace

void add_scene_commands(CLI::App& app) {
  auto plan_options = std::make_shared<SceneOptions>();
  auto* plan_command = app.add_subcommand("plan", "Print what a scene will compute and why");
  add_scene_options(*plan_command, *plan_options);
  plan_command->callback([plan_options] {
    const auto [scene, plan, shear] = scene_and_plan(*plan_options);
    if (plan_options->json) {
      fmt::print("{}\n", plan_json(scene, plan).dump(2));
    } else {
      print_plan(scene, plan);
    }
  });

  auto run_options = std::make_shared<SceneOptions>();
  auto* run = app.add_subcommand("run", "Execute a scene's plan into its output folder (resumes from its checkpoint)");
  add_scene_options(*run, *run_options);
  run->add_option("--out", run_options->out, "Output folder instead of the scene's run.output");
  run->add_flag("--quiet", run_options->quiet, "No progress display");
  run->callback([run_options] {
    const auto [scene, plan, shear] = scene_and_plan(*run_options);
    if (run_options->out) require_output_path("--out", *run_options->out);
    const std::filesystem::path out = run_options->out.value_or(scene.output);
    const nlohmann::json planned = plan_json(scene, plan);
    const nlohmann::json provenance = {{"scene_file", run_options->scene},
                                       {"plan", planned},
                                       {"build", build_json()},
                                       {"threads", plan.threads},
                                       {"seed", scene.shear.seed}};
    if (scene.kind == SceneKind::collision) {
      const CollisionSetup& setup = scene.collision;
      const CollisionMeasurement measured = simulate_collision(setup);
      const auto analytic = setup.model == ContactModel::series ? reference::series_collision(setup.ratio)
                                                                : reference::parallel_collision(setup.ratio);
      nlohmann::json simulated = outcome_json(measured.contact_time, measured.restitution);
      simulated["steps"] = measured.steps;
      const auto error = [](const std::optional<double>& got, const std::optional<double>& want) {
        return got && want ? nlohmann::json(*got - *want) : nlohmann::json(nullptr);
      };
      nlohmann::json result = {
          {"scene", scene.name},
          {"units", "time in T_n = sqrt(m/K) (contact_time is T_c/T_n); restitution e dimensionless"},
          {"parameters", collision_parameters_json(setup, measured.approach_speed)},
          {"critical_ratio", setup.model == ContactModel::series ? reference::series_critical_ratio()
                                                                 : reference::parallel_critical_ratio()},
          {"analytic", outcome_json(analytic.contact_time, analytic.restitution)},
          {"simulated", simulated},
          {"error",
           {{"contact_time", error(measured.contact_time, analytic.contact_time)},
            {"restitution", measured.restitution - analytic.restitution}}},
          {"provenance", provenance}};
      write_file_atomically(out / "scene.toml", scene.source);
      write_file_atomically(out / "plan.json", planned.dump(2) + "\n");
      write_file_atomically(out / "collision.json", result.dump(2) + "\n");
      if (run_options->json) {
        fmt::print("{}\n", result.dump(2));
      } else {
        print_plan(scene, plan);
        const auto show = [](const std::optional<double>& t) {
          return t ? fmt::format("{:.10g}", *t) : std::string("sticks");
        };
        fmt::print("  analytic   T_c/T_n = {:<16}  e = {:.10g}\n", show(analytic.contact_time), analytic.restitution);
        fmt::print("  simulated  T_c/T_n = {:<16}  e = {:.10g}  ({} steps)\n", show(measured.contact_time),
                   measured.restitution, measured.steps);
        fmt::print("  wrote      {}/ (collision.json, plan.json, scene.toml)\n", out.string());
      }
      return;
    }
    RunRequest execution;
    execution.out = out;
    execution.checkpoint = out / "checkpoint.bin";
    execution.dump_every = scene.dump_every;
    execution.progress = !run_options->quiet;
    execution.provenance = provenance;
    execution.extra_files = {{"scene.toml", scene.source}, {"plan.json", planned.dump(2) + "\n"}};
    const RunOutcome outcome = run_into_folder(*shear, execution);
    if (outcome.status == RunStatus::interrupted) {
      fmt::print(stderr, "shearbench: {}\n", outcome.note);
      throw Interrupted{};
    }
    const nlohmann::json& summary = outcome.summary;
    if (run_options->json) {
      fmt::print("{}\n", summary.dump(2));
    } else {
      print_plan(scene, plan);
      const auto& units = summary["units"];
      fmt::print(
          "  units      the scene's: a = {}, m = {}, T_n = sqrt(m/K) = {:.6g}; stress is force per area in "
          "them\n",
          units["radius_a"].get<double>(), units["mass_m"].get<double>(), units["spring_time_T_n"].get<double>());
      fmt::print("  wrote      {}/ (summary.json, stress_series.csv, velocity_profile.csv, checkpoint.bin)\n",
                 out.string());
    }
  });
}

}  // namespace shearbench::cli
