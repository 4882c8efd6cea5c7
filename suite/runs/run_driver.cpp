#include <shearbench/runs/run_driver.hpp>

#include <algorithm>
#include <chrono>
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
#include <shearbench/harness/packing.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/formats/configuration_dump.hpp>
#include <shearbench/formats/json_output.hpp>
#include <shearbench/formats/run_files.hpp>

namespace shearbench {
namespace {

// The same folder, however spelled ("", ".", "./x/..").
bool same_folder(const std::filesystem::path& a, const std::filesystem::path& b) {
  const auto canonical = [](const std::filesystem::path& p) {
    std::error_code ignored;
    return std::filesystem::weakly_canonical(std::filesystem::absolute(p.empty() ? "." : p), ignored);
  };
  return canonical(a) == canonical(b);
}

}  // namespace

RunOutcome run_into_folder(const CheckedShearScene& checked, const RunRequest& request, RunObserver* observer) {
  const auto started = std::chrono::steady_clock::now();
  const ShearScene& s = *checked;
  validate_configuration_dump(request.dump_every, request.out, s.steps);
  const std::filesystem::path& checkpoint = request.checkpoint;
  if (!checkpoint.empty() && std::filesystem::is_directory(checkpoint)) {
    throw std::invalid_argument(fmt::format("checkpoint {} is a folder: it must name a file", checkpoint.string()));
  }
  // With any output, SIGINT/SIGTERM stop at a step boundary (from here on, the
  // packing included) so that the run can checkpoint and release its folder;
  // without, they end the process as usual. A caller's flag replaces them.
  const StopOnSignal signals(!request.stop && (!checkpoint.empty() || !request.out.empty()));
  const std::atomic<bool>& stop = request.stop ? *request.stop : signals.requested();
  // One writer per output: taken before the checkpoint is looked at, so that a
  // second run cannot resume the first's live checkpoint. A folder the lock
  // creates is removed again if the run ends without writing into it.
  std::optional<OutputLock> folder_lock, checkpoint_lock;
  if (!request.out.empty() && request.lock_output)
    folder_lock.emplace(request.out, kFolderLockName, "output folder " + request.out.string());
  if (!checkpoint.empty() && request.lock_output &&
      (request.out.empty() || !same_folder(checkpoint.parent_path(), request.out))) {
    checkpoint_lock.emplace(checkpoint.parent_path(), fmt::format(".{}.lock", checkpoint.filename().string()),
                            "checkpoint " + checkpoint.string());
  }
  if (!request.out.empty()) std::filesystem::create_directories(request.out);
  const bool resuming = !checkpoint.empty() && std::filesystem::exists(checkpoint);
  double acceptance = NAN, overlap = NAN;  // unknown when resuming
  std::optional<SystemState> initial;
  if (!resuming) {
    try {
      initial = initial_shear_state(checked, &acceptance, request.progress, &overlap, &stop);
    } catch (const PackingInterrupted& stopped) {
      RunOutcome o;
      o.status = RunStatus::interrupted;
      o.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      o.note = fmt::format("{}; nothing was written (no step had run): rerun the same command to start again",
                           stopped.what());
      return o;
    }
  }
  ShearRun run = [&] {
    if (resuming) {
      ShearRun resumed = ShearRun::resume(checked, checkpoint);
      if (observer) observer->resumed(resumed);
      return resumed;
    }
    if (observer) observer->started(*initial, overlap);
    return ShearRun(checked, *initial);
  }();
  const std::uint64_t first_step = run.step();
  ConfigurationDump dump(request.out / kConfigurationDumpFile, s, request.dump_every, run.state(), resuming);
  Progress progress(resuming ? fmt::format("{} (resumed at step {})", request.command, run.step()) : request.command,
                    s.steps, request.progress && Progress::terminal());
  // The last good state on disk: the checkpoint resumed from, or the last one written.
  std::optional<std::uint64_t> good_checkpoint;
  if (resuming) good_checkpoint = run.step();
  const auto write_checkpoint = [&] {
    if (checkpoint.empty() || good_checkpoint == run.step()) return;  // already on disk
    if (observer) observer->checkpointing(run);
    run.write_checkpoint(checkpoint);
    good_checkpoint = run.step();
  };
  const auto outcome = [&](RunStatus status) {
    RunOutcome o;
    o.status = status;
    o.step = run.step();
    o.steps_taken = run.step() - first_step;
    o.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return o;
  };
  // The step of the next periodic checkpoint (none: the largest step).
  const auto after = [](std::uint64_t step, std::uint64_t interval) {
    return interval == 0 || interval > std::numeric_limits<std::uint64_t>::max() - step
               ? std::numeric_limits<std::uint64_t>::max()
               : step + interval;
  };
  std::uint64_t next_checkpoint = after(run.step(), request.checkpoint_every);
  while (!run.finished()) {
    const std::uint64_t pause = observer ? observer->next_pause(run.step()) : std::numeric_limits<std::uint64_t>::max();
    const std::uint64_t target = std::min({next_checkpoint, pause, s.steps});
    try {
      run.advance(
          target,
          [&](std::uint64_t step) {
            progress.update(step);
            if (dump.due(step)) dump.write(run.state());
          },
          &stop);
      if (run.step() == target) {
        const bool observer_asks = observer && run.step() == pause && observer->paused(run);
        if (observer_asks || run.step() == next_checkpoint || run.finished()) write_checkpoint();
        if (run.step() == next_checkpoint) next_checkpoint = after(next_checkpoint, request.checkpoint_every);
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
    if (stop && !run.finished()) {
      progress.finish();
      write_checkpoint();
      RunOutcome o = outcome(RunStatus::interrupted);
      o.note =
          checkpoint.empty()
              ? fmt::format("interrupted at step {} of {}; no checkpoint was requested, so nothing was written",
                            run.step(), s.steps)
              : fmt::format("interrupted at step {} of {}; checkpoint {} written: rerun the same command to resume",
                            run.step(), s.steps, checkpoint.string());
      return o;
    }
  }
  progress.finish();
  ShearResult result = run.result();
  result.packing_acceptance = acceptance;
  result.initial_overlap = overlap;
  RunOutcome o = outcome(RunStatus::finished);
  o.summary = run_summary_json(s, result, request.command);
  o.summary["resumed"] = resuming;
  o.summary["provenance"] = request.provenance;
  o.summary["openmp"] = openmp_json();  // what this invocation ran with
  if (!request.out.empty()) {
    const std::filesystem::path& dir = request.out;
    for (const auto& [name, contents] : request.extra_files) write_file_atomically(dir / name, contents);
    write_file_atomically(dir / kStressSeriesFile, stress_series_csv(s, result));
    write_file_atomically(dir / kVelocityProfileFile, velocity_profile_csv(s, result));
    if (request.write_summary) write_file_atomically(dir / kRunSummaryFile, o.summary.dump(2) + "\n");
    dump.finish();
  }
  if (observer) observer->finished(run, o.summary);
  return o;
}

}  // namespace shearbench
