#include <shearbench/runs/shear_execution.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include <shearbench/io/atomic_file.hpp>
#include <shearbench/io/output_lock.hpp>
#include <shearbench/io/progress.hpp>
#include <shearbench/io/stop_on_signal.hpp>
#include <shearbench/io/validate.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/formats/configuration_dump.hpp>
#include <shearbench/formats/json_output.hpp>

namespace shearbench {
namespace {

// A number, or null where it is not one (no averaged samples, an empty bin).
// This invocation's kernel time by phase: seconds, the fraction of
// invocation_wall_seconds (null without wall time) and microseconds per step
// (null without steps). The phases leave out the harness's own work (sample
// bookkeeping, state checks), which `other` holds.
nlohmann::json phases_json(const ShearResult& result) {
  const double wall = result.invocation_wall_seconds;
  const auto steps = static_cast<double>(result.invocation_steps);
  nlohmann::json phases = nlohmann::json::object();
  auto add = [&](std::string_view name, double seconds) {
    phases[std::string(name)] = {
        {"seconds", seconds},
        {"fraction", wall > 0.0 ? nlohmann::json(seconds / wall) : nlohmann::json(nullptr)},
        {"per_step_us", steps > 0.0 ? nlohmann::json(1e6 * seconds / steps) : nlohmann::json(nullptr)}};
  };
  const KernelPhaseTimes& times = result.invocation_phase_seconds;
  for (const KernelPhase& phase : kKernelPhases) add(phase.name, times.*phase.seconds);
  add("other", std::max(0.0, wall - times.total()));
  return phases;
}

nlohmann::json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json tensor_or_null(const ShearResult& result, const Mat3& tensor) {
  return result.has_averages() ? tensor_json(tensor) : nlohmann::json(nullptr);
}

nlohmann::json segments_json(const ShearResult& result) {
  nlohmann::json segments = nlohmann::json::array();
  for (const RunSegment& s : result.segments) {
    segments.push_back(
        {{"kernel", s.kernel}, {"threads", s.threads}, {"first_step", s.first_step + 1}, {"last_step", s.last_step}});
  }
  return segments;
}

nlohmann::json summary_json(const ShearScene& scene, const ShearResult& result) {
  const double r = scene.law.dashpot;
  const double ratio = scene.law.ratio(scene.mass);  // T_n/T_r
  return {
      {"command", "shear"},
      // The scene's own units: what a, m and T_n are in them (1, 1, 1 from the
      // command line; a scene file may choose others).
      {"units",
       {{"radius_a", scene.radius},
        {"mass_m", scene.mass},
        {"spring_time_T_n", scene.spring_time()},
        {"meaning",
         "every dimensional value is in the scene's units of length, mass and time, in which a, m and "
         "T_n = sqrt(m/K) have the values given here; stress is force per area in those units, "
         "sigma a T_n^2 / m in the paper's dimensionless form"}}},
      {"stress_convention", "tension positive (paper eqs. 13, 22): sigma = -(P_collisional + P_streaming)"},
      // Every field of the scene (scene_fields.hpp), then what follows from them.
      {"parameters",
       [&] {
         nlohmann::json parameters = scene_parameters_json(scene);
         parameters["ratio"] = ratio;
         parameters["box_side"] = result.side;
         return parameters;
       }()},
      {"build", build_json()},
      {"stress",
       {{"collisional", tensor_or_null(result, result.mean_collisional)},
        {"streaming", tensor_or_null(result, result.mean_streaming)},
        {"total", tensor_or_null(result, result.mean_total())}}},
      // C2 = 2 a sigma_xz / (R gamma) (reference/PHYSICS.md section 7); undefined without shear or dashpot.
      {"effective_viscosity_C2",
       std::isfinite(r) && scene.shear_rate != 0.0
           ? number_or_null(2.0 * scene.radius * result.mean_total()(0, 2) / (r * scene.shear_rate))
           : nlohmann::json(nullptr)},
      {"mean_contacts_per_particle", number_or_null(result.mean_contacts_per_particle)},
      {"averaged_samples", result.averaged_samples},
      // Per bin: null where no particle was ever seen (sampling off, an empty bin).
      {"velocity_profile",
       [&] {
         nlohmann::json bins = nlohmann::json::array();
         for (const double v : result.velocity_profile) bins.push_back(number_or_null(v));
         return bins;
       }()},
      {"segments", segments_json(result)},
      {"rebuilds", result.counters.rebuilds},
      {"packing_acceptance",
       std::isnan(result.packing_acceptance) ? nlohmann::json(nullptr) : nlohmann::json(result.packing_acceptance)},
      {"initial_largest_overlap", number_or_null(result.initial_overlap)},
      // Over every invocation of a resumed run (and every kernel of its
      // segments), then of this invocation alone (null rate when it took no steps).
      {"wall_seconds", result.wall_seconds},
      {"particle_steps_per_second", result.particle_steps_per_second},
      {"invocation_steps", result.invocation_steps},
      {"invocation_serial_steps", result.invocation_serial_steps},
      {"invocation_wall_seconds", result.invocation_wall_seconds},
      {"invocation_particle_steps_per_second", number_or_null(result.invocation_particle_steps_per_second)},
      {"phases", phases_json(result)},
  };
}

std::string stress_series_csv(const ShearResult& result) {
  // Header first, no comment lines (pandas, gnuplot); units and convention are
  // in summary.json beside it and in reference/PHYSICS.md section 8.
  std::string csv = "step,time,strain,contacts_per_particle";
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
  // Header first, no comment lines (pandas, gnuplot). affine = shear_rate * z;
  // count = particles seen in the bin over the averaged samples; standard_error
  // of velocity_x from the spread of the per-sample bin means, samples taken as
  // independent. An empty bin's velocity and a standard error from fewer than
  // two samples are nan (pandas and gnuplot read it as missing), never 0.
  std::string csv = "z,velocity_x,affine,count,standard_error\n";
  const auto bins = static_cast<double>(result.velocity_profile.size());
  for (std::size_t b = 0; b < result.velocity_profile.size(); ++b) {
    const double z = (static_cast<double>(b) + 0.5) / bins * result.side;
    csv += fmt::format("{:.10g},{:.10g},{:.10g},{:.0f},{:.10g}\n", z, result.velocity_profile[b], shear_rate * z,
                       result.profile_count[b], result.profile_standard_error[b]);
  }
  return csv;
}

// The same folder, however spelled ("", ".", "./x/..").
bool same_folder(const std::filesystem::path& a, const std::filesystem::path& b) {
  const auto canonical = [](const std::filesystem::path& p) {
    std::error_code ignored;
    return std::filesystem::weakly_canonical(std::filesystem::absolute(p.empty() ? "." : p), ignored);
  };
  return canonical(a) == canonical(b);
}

}  // namespace

nlohmann::json execute_shear(const CheckedShearScene& checked, const ShearExecution& execution) {
  const ShearScene& s = *checked;
  require_at_least("checkpoint interval", static_cast<long long>(execution.checkpoint_every), 1);
  validate_configuration_dump(execution.dump_every, execution.out, s.steps);
  const std::filesystem::path& checkpoint = execution.checkpoint;
  if (!checkpoint.empty() && std::filesystem::is_directory(checkpoint)) {
    throw std::invalid_argument(fmt::format("checkpoint {} is a folder: it must name a file", checkpoint.string()));
  }
  // With any output, SIGINT/SIGTERM stop at a step boundary (from here on, the
  // packing included) so that the run can checkpoint and release its folder;
  // without, they end the process as usual.
  const StopOnSignal stop(!checkpoint.empty() || !execution.out.empty());
  // One writer per output: taken before the checkpoint is looked at, so that a
  // second run cannot resume the first's live checkpoint. A folder the lock
  // creates is removed again if the run ends without writing into it.
  std::optional<OutputLock> folder_lock, checkpoint_lock;
  if (!execution.out.empty())
    folder_lock.emplace(execution.out, kFolderLockName, "output folder " + execution.out.string());
  if (!checkpoint.empty() && (execution.out.empty() || !same_folder(checkpoint.parent_path(), execution.out))) {
    checkpoint_lock.emplace(checkpoint.parent_path(), fmt::format(".{}.lock", checkpoint.filename().string()),
                            "checkpoint " + checkpoint.string());
  }
  const auto release_locks = [&] {
    if (checkpoint_lock) checkpoint_lock->release();
    if (folder_lock) folder_lock->release();
  };
  const bool resuming = !checkpoint.empty() && std::filesystem::exists(checkpoint);
  double acceptance = NAN, overlap = NAN;  // unknown when resuming
  ShearRun run = resuming ? ShearRun::resume(checked, checkpoint)
                          : ShearRun(checked, initial_shear_state(checked, &acceptance, execution.progress, &overlap));
  ConfigurationDump dump(execution.out / kConfigurationDumpFile, s, execution.dump_every, run.state(), resuming);
  Progress progress(resuming ? fmt::format("shear (resumed at step {})", run.step()) : std::string("shear"), s.steps,
                    execution.progress && Progress::terminal());
  // The last good state on disk: the checkpoint resumed from, or the last one written.
  std::optional<std::uint64_t> good_checkpoint;
  if (resuming) good_checkpoint = run.step();
  while (!run.finished()) {
    try {
      run.advance(
          run.step() + execution.checkpoint_every,
          [&](std::uint64_t step) {
            progress.update(step);
            if (dump.due(step)) dump.write(run.state());
          },
          &stop.requested());
      if (!checkpoint.empty()) {
        run.write_checkpoint(checkpoint);
        good_checkpoint = run.step();
      }
    } catch (const UnstableRunError& error) {
      progress.finish();
      // ShearRun refuses to checkpoint a bad state, so the file is untouched.
      throw std::runtime_error(fmt::format(
          "{}; {}; no results were written", error.what(),
          checkpoint.empty() ? std::string("no checkpoint was requested")
          : good_checkpoint  ? fmt::format("checkpoint {} (step {}) is the last good state and was kept",
                                           checkpoint.string(), *good_checkpoint)
                             : fmt::format("no checkpoint had been written yet ({} is absent)", checkpoint.string())));
    }
    if (stop.requested()) {
      progress.finish();
      if (checkpoint.empty()) {
        fmt::print(stderr,
                   "shearbench: interrupted at step {} of {}; no checkpoint was requested, so nothing was "
                   "written\n",
                   run.step(), s.steps);
      } else {
        fmt::print(stderr,
                   "shearbench: interrupted at step {} of {}; checkpoint {} written: rerun the same command to "
                   "resume\n",
                   run.step(), s.steps, checkpoint.string());
      }
      release_locks();  // std::exit runs no destructors of this frame
      std::exit(130);
    }
  }
  progress.finish();
  ShearResult result = run.result();
  result.packing_acceptance = acceptance;
  result.initial_overlap = overlap;
  nlohmann::json summary = summary_json(s, result);
  summary["resumed"] = resuming;
  summary["provenance"] = execution.provenance;
  summary["openmp"] = openmp_json();  // what this invocation ran with
  if (!execution.out.empty()) {
    const std::filesystem::path& dir = execution.out;
    for (const auto& [name, contents] : execution.extra_files) write_file_atomically(dir / name, contents);
    write_file_atomically(dir / "stress_series.csv", stress_series_csv(result));
    write_file_atomically(dir / "velocity_profile.csv", profile_csv(result, s.shear_rate));
    write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
    dump.finish();
  }
  return summary;
}

}  // namespace shearbench
