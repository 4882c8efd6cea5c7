// `shearbench rheology STUDY`: every point of a rheology study, each a resumable
// run in its own folder (shearbench/runs/rheology_point.hpp), points already done skipped,
// one or more side by side, then the study's tables (shearbench/runs/rheology_tables.hpp).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <regex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include <shearbench/io/atomic_file.hpp>
#include <shearbench/io/output_lock.hpp>
#include <shearbench/io/stop_on_signal.hpp>
#include <shearbench/runs/rheology_point.hpp>
#include <shearbench/runs/rheology_study.hpp>
#include <shearbench/runs/rheology_tables.hpp>

#include "commands.hpp"

namespace shearbench::cli {
namespace {

struct Options {
  std::string study;
  std::optional<std::string> out;  // absent: the study's run.output
  int jobs = 1;
  std::string only;
  bool list = false;
  bool quiet = false;
};

double particle_steps(const RheologyPoint& p) {
  return static_cast<double>(p.scene->particles) * static_cast<double>(p.scene->steps);
}

void run_study(const Options& options) {
  if (options.jobs < 1 || options.jobs > 64) {
    throw std::invalid_argument(fmt::format("--jobs = {} is out of range: it must be from 1 to 64", options.jobs));
  }
  RheologyStudy study = load_rheology_study(options.study);
  if (options.out) require_output_path("--out", *options.out);
  const std::filesystem::path out = options.out ? std::filesystem::path(*options.out) : study.output;
  require_output_path("run.output", out);
  std::vector<const RheologyPoint*> selected;
  const std::regex only(options.only.empty() ? ".*" : options.only);
  for (RheologyPoint& p : study.points) {
    if (options.jobs > 1) p.scene = p.scene.serial();  // one core per point
    if (std::regex_search(p.id, only)) selected.push_back(&p);
  }
  if (selected.empty())
    throw std::invalid_argument(fmt::format("--only '{}' matches no point of the study", options.only));

  double total_work = 0.0, pending_work = 0.0;
  std::vector<const RheologyPoint*> pending;
  for (const RheologyPoint* p : selected) {
    total_work += particle_steps(*p);
    if (!rheology_point_done(out / p->id)) {
      pending.push_back(p);
      pending_work += particle_steps(*p);
    }
  }
  if (options.list) {
    for (const RheologyPoint* p : selected) {
      fmt::print("{:<34} {:>12} steps {:>10.3g} particle-steps  {}\n", p->id, p->scene->steps, particle_steps(*p),
                 rheology_point_done(out / p->id) ? "done" : "to do");
    }
    fmt::print("{} points, {} to do: {:.3g} of {:.3g} particle-steps\n", selected.size(), pending.size(), pending_work,
               total_work);
    return;
  }
  // One writer per study: a second `rheology` into the same folder would run
  // the same points from the same checkpoints.
  StopOnSignal stop_on_signal(true);
  OutputLock lock(out, kFolderLockName, "study folder " + out.string());
  write_file_atomically(out / "study.toml", study.source);

  const std::atomic<bool>& stop = stop_on_signal.requested();
  std::atomic<std::size_t> next{0};
  std::mutex report;
  std::size_t done = selected.size() - pending.size();
  double work_done = 0.0;
  std::vector<std::string> failures;
  const auto started = std::chrono::steady_clock::now();
  const auto worker = [&] {
    for (std::size_t k = next++; k < pending.size() && !stop; k = next++) {
      const RheologyPoint& point = *pending[k];
      try {
        const PointRunInfo info = run_rheology_point(point, out / point.id, &stop);
        const std::lock_guard guard(report);
        if (!info.finished) continue;
        ++done;
        work_done += particle_steps(point);
        // The tables after every point, so that an interrupted study's are current.
        write_tables(study, out);
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        const double rate = work_done / elapsed;
        if (!options.quiet) {
          fmt::print(stderr, "rheology: {}/{} points done: {} in {:.1f} s ({:.3g} particle-steps/s); ETA {:.0f} s\n",
                     done, selected.size(), point.id, info.wall_seconds,
                     static_cast<double>(info.steps_taken) * static_cast<double>(point.scene->particles) /
                         std::max(info.wall_seconds, 1e-9),
                     (pending_work - work_done) / std::max(rate, 1e-9));
        }
      } catch (const std::exception& error) {
        const std::lock_guard guard(report);
        failures.push_back(fmt::format("{}: {}", point.id, error.what()));
        fmt::print(stderr, "rheology: point {} failed: {}\n", point.id, error.what());
      }
    }
  };
  std::vector<std::thread> workers;
  for (int j = 1; j < options.jobs; ++j) workers.emplace_back(worker);
  worker();
  for (std::thread& t : workers) t.join();
  write_tables(study, out);
  if (stop) {
    fmt::print(stderr,
               "rheology: stopped; the running points wrote their checkpoints: run the same command to resume\n");
    throw Interrupted{};
  }
  if (!failures.empty()) {
    std::string all;
    for (const std::string& f : failures) all += "\n  " + f;
    throw std::runtime_error(fmt::format("{} of {} points failed:{}", failures.size(), pending.size(), all));
  }
  if (!options.quiet) fmt::print(stderr, "rheology: {} points done; table {}\n", done, (out / "points.csv").string());
}

}  // namespace

void add_rheology_command(CLI::App& app) {
  auto options = std::make_shared<Options>();
  auto* command = app.add_subcommand(
      "rheology", "Run a rheology study (suite/studies/README.md): every point a resumable run in its own folder");
  command->add_option("study", options->study, "study file (a scene file with a [study] table)")->required();
  command->add_option("--out", options->out, "output folder (default: the study's run.output)");
  command->add_option("--jobs", options->jobs, "points run side by side, one thread each (1..64)");
  command->add_option("--only", options->only, "run only the points whose id matches this regular expression");
  command->add_flag("--list", options->list, "list the points, their cost and which are done; run nothing");
  command->add_flag("--quiet", options->quiet, "no progress lines");
  command->callback([options] { run_study(*options); });
}

}  // namespace shearbench::cli
