// `shearbench shear`: one sheared periodic box.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/suite/atomic_file.hpp>
#include <shearbench/suite/collision.hpp>
#include <shearbench/suite/progress.hpp>
#include <shearbench/suite/shear_run.hpp>
#include <shearbench/suite/validate.hpp>

#include "commands.hpp"
#include "stop_on_signal.hpp"
#include "json_output.hpp"
#include "model_option.hpp"

namespace shearbench::cli {
namespace {

nlohmann::json summary_json(const ShearScene& scene, double ratio, const ShearResult& result) {
  const double r = scene.law.dashpot;
  return {
      {"command", "shear"},
      {"units", "a = 1, m = 1, T_n = 1; stress in m/(a T_n^2)"},
      {"stress_convention", "tension positive (paper eqs. 13, 22): sigma = -(P_collisional + P_streaming)"},
      {"parameters",
       {{"n", scene.particles}, {"phi", scene.volume_fraction}, {"ratio", ratio}, {"model", to_string(scene.model)},
        {"shear_rate", scene.shear_rate}, {"dt", scene.dt}, {"steps", scene.steps}, {"warmup", scene.warmup_steps},
        {"sample_every", scene.sample_every}, {"kernel", scene.kernel}, {"threads", scene.threads},
        {"seed", scene.seed}, {"skin", scene.skin}, {"contact_distance", scene.law.contact_distance},
        {"packing_sweeps", scene.packing_sweeps}, {"box_side", result.side}}},
      {"build", build_json()},
      {"stress",
       {{"collisional", tensor_json(result.mean_collisional)},
        {"streaming", tensor_json(result.mean_streaming)},
        {"total", tensor_json(result.mean_total())}}},
      // C2 = 2 a sigma_xz / (R gamma) (PHYSICS.md section 4); undefined without shear or dashpot.
      {"effective_viscosity_C2", std::isfinite(r) && scene.shear_rate != 0.0
                                     ? nlohmann::json(2.0 * scene.radius * result.mean_total()(0, 2) /
                                                      (r * scene.shear_rate))
                                     : nlohmann::json(nullptr)},
      {"mean_contacts_per_particle", result.mean_contacts_per_particle},
      {"averaged_samples", result.averaged_samples},
      {"velocity_profile", result.velocity_profile},
      {"rebuilds", result.counters.rebuilds},
      {"packing_acceptance", std::isnan(result.packing_acceptance) ? nlohmann::json(nullptr)
                                                                   : nlohmann::json(result.packing_acceptance)},
      {"wall_seconds", result.wall_seconds},
      {"particle_steps_per_second", result.particle_steps_per_second},
  };
}

std::string stress_series_csv(const ShearResult& result) {
  std::string csv = "# stress time series, tension positive, units m/(a T_n^2); c = collisional, s = streaming\n"
                    "step,time,strain,contacts_per_particle";
  for (const char* part : {"c", "s"})
    for (const char* component : {"xx", "yy", "zz", "xy", "xz", "yz"}) csv += fmt::format(",{}_{}", part, component);
  csv += "\n";
  for (const StressSample& s : result.samples) {
    csv += fmt::format("{},{:.10g},{:.10g},{:.10g}", s.step, s.time, s.strain, s.contacts_per_particle);
    for (const Mat3* t : {&s.collisional, &s.streaming}) {
      const Mat3& m = *t;
      csv += fmt::format(",{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}", m(0, 0), m(1, 1), m(2, 2), m(0, 1),
                         m(0, 2), m(1, 2));
    }
    csv += "\n";
  }
  return csv;
}

std::string profile_csv(const ShearResult& result, double shear_rate) {
  std::string csv = "# time-averaged mean velocity profile; affine = shear_rate * z\nz,velocity_x,affine\n";
  const auto bins = static_cast<double>(result.velocity_profile.size());
  for (std::size_t b = 0; b < result.velocity_profile.size(); ++b) {
    const double z = (static_cast<double>(b) + 0.5) / bins * result.side;
    csv += fmt::format("{:.10g},{:.10g},{:.10g}\n", z, result.velocity_profile[b], shear_rate * z);
  }
  return csv;
}

}  // namespace

void add_shear_command(CLI::App& app) {
  struct Options {
    ShearScene scene;
    double ratio = 0.3;
    std::string out;
    std::string checkpoint;
    std::uint64_t checkpoint_every = 10000;
    bool json = false;
    bool quiet = false;
  };
  auto options = std::make_shared<Options>();
  ShearScene& scene = options->scene;
  auto* command = app.add_subcommand("shear", "Run a sheared periodic box (Lees-Edwards) and report mean stresses");
  command->add_option("--n", scene.particles, "Number of particles N")->capture_default_str();
  command->add_option("--phi", scene.volume_fraction, "Volume fraction, in (0, 0.7405]")->capture_default_str();
  command->add_option("--ratio", options->ratio, "T_n/T_r, >= 0 (0: no relaxation)")->capture_default_str();
  add_model_option(*command, scene.model);
  command->add_option("--shear-rate", scene.shear_rate, "Shear rate gamma T_n")->capture_default_str();
  command->add_option("--dt", scene.dt, "Time step dt/T_n")->capture_default_str();
  command->add_option("--steps", scene.steps, "Number of steps")->capture_default_str();
  command->add_option("--warmup", scene.warmup_steps, "Steps before averaging starts")->capture_default_str();
  command->add_option("--sample-every", scene.sample_every, "Steps between stress samples")->capture_default_str();
  command->add_option("--contact-distance", scene.law.contact_distance, "r0/a, in [2, 4] (2 + 2h for a coating h)")
      ->capture_default_str();
  command->add_option("--kernel", scene.kernel, "Contact kernel (see `shearbench kernels`)")->capture_default_str();
  command->add_option("--threads", scene.threads, "OpenMP threads")->capture_default_str();
  command->add_option("--seed", scene.seed, "Seed of the initial packing")->capture_default_str();
  command->add_option("--skin", scene.skin, "Neighbour-list skin / a")->capture_default_str();
  command->add_option("--packing-sweeps", scene.packing_sweeps, "Random trial moves per particle when packing")
      ->capture_default_str();
  command->add_option("--out", options->out, "Write stress_series.csv, velocity_profile.csv and summary.json here");
  command->add_option("--checkpoint", options->checkpoint,
                      "Checkpoint file: resumed from when it exists, written every --checkpoint-every steps, at "
                      "the end, and on SIGINT/SIGTERM (then the run stops with status 130)");
  command->add_option("--checkpoint-every", options->checkpoint_every, "Steps between checkpoints")
      ->capture_default_str();
  command->add_flag("--json", options->json, "Print one JSON object with the parameters and the results");
  command->add_flag("--quiet", options->quiet, "No progress display");
  command->callback([options] {
    ShearScene& s = options->scene;
    require_range("ratio T_n/T_r", options->ratio, 0.0, 1e12);
    s.law.stiffness = 1.0;
    s.law.dashpot = dashpot_for_ratio(options->ratio);
    validate(s);
    require_at_least("checkpoint interval", static_cast<long long>(options->checkpoint_every), 1);
    const std::filesystem::path checkpoint = options->checkpoint;
    const bool resuming = !checkpoint.empty() && std::filesystem::exists(checkpoint);
    double acceptance = NAN;  // unknown when resuming
    ShearRun run = resuming ? ShearRun::resume(s, checkpoint) : ShearRun(s, initial_shear_state(s, &acceptance));
    // Only now that the input is known to be good may anything be written.
    if (!options->out.empty()) std::filesystem::create_directories(options->out);
    const StopOnSignal stop(!checkpoint.empty());
    Progress progress(resuming ? fmt::format("shear (resumed at step {})", run.step()) : std::string("shear"),
                      s.steps, !options->quiet && Progress::terminal());
    while (!run.finished()) {
      run.advance(run.step() + options->checkpoint_every, [&](std::uint64_t step) { progress.update(step); },
                  &stop.requested());
      if (!checkpoint.empty()) run.write_checkpoint(checkpoint);
      if (stop.requested()) {
        progress.finish();
        fmt::print(stderr, "shearbench: interrupted at step {} of {}; checkpoint {} written: rerun the same "
                           "command to resume\n", run.step(), s.steps, checkpoint.string());
        std::exit(130);
      }
    }
    progress.finish();
    ShearResult result = run.result();
    result.packing_acceptance = acceptance;
    const nlohmann::json summary = summary_json(s, options->ratio, result);
    if (!options->out.empty()) {
      const std::filesystem::path dir = options->out;
      write_file_atomically(dir / "stress_series.csv", stress_series_csv(result));
      write_file_atomically(dir / "velocity_profile.csv", profile_csv(result, s.shear_rate));
      write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
    }
    if (options->json) {
      fmt::print("{}\n", summary.dump(2));
    } else {
      const Mat3 total = result.mean_total();
      fmt::print("N = {}, phi = {}, T_n/T_r = {}, gamma T_n = {}, {} steps with kernel {}\n", s.particles,
                 s.volume_fraction, options->ratio, s.shear_rate, s.steps, s.kernel);
      fmt::print("  sigma (tension positive): xx {:.5g}  yy {:.5g}  zz {:.5g}  xz {:.5g}\n", total(0, 0), total(1, 1),
                 total(2, 2), total(0, 2));
      fmt::print("  contacts per particle {:.4g}, {:.4g} particle-steps/s\n", result.mean_contacts_per_particle,
                 result.particle_steps_per_second);
    }
  });
}

}  // namespace shearbench::cli
