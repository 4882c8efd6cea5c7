// `shearbench rheology STUDY`: every point of a rheology study, each a resumable
// run in its own folder (shearbench/runs/rheology_point.hpp), points already done skipped,
// one or more side by side (shearbench/runs/study_runner.hpp), then the study's tables.

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <shearbench/io/atomic_file.hpp>
#include <shearbench/io/output_lock.hpp>
#include <shearbench/io/stop_on_signal.hpp>
#include <shearbench/runs/rheology_point.hpp>
#include <shearbench/runs/rheology_study.hpp>
#include <shearbench/runs/study_runner.hpp>

#include "commands.hpp"
#include "integer_option.hpp"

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

void run_study(const Options& options) {
  if (options.jobs < 1 || options.jobs > 64) {
    throw std::invalid_argument(fmt::format("--jobs = {} is out of range: it must be from 1 to 64", options.jobs));
  }
  RheologyStudy study = load_rheology_study(options.study);
  if (options.out) require_output_path("--out", *options.out);
  const std::filesystem::path out = options.out ? std::filesystem::path(*options.out) : study.output;
  require_output_path("run.output", out);
  std::vector<const RheologyPoint*> selected;
  const std::regex only = [&] {
    try {
      return std::regex(options.only.empty() ? ".*" : options.only);
    } catch (const std::regex_error& error) {
      throw std::invalid_argument(
          fmt::format("--only = '{}' is not a regular expression (ECMAScript): {}", options.only, error.what()));
    }
  }();
  for (RheologyPoint& p : study.points) {
    if (options.jobs > 1) p.scene = p.scene.serial();  // one core per point
    if (std::regex_search(p.id, only)) selected.push_back(&p);
  }
  if (selected.empty())
    throw std::invalid_argument(fmt::format("--only '{}' matches no point of the study", options.only));

  // Every point of the study, selected or not: one whose summary records
  // another scene refuses the study (rheology_point_status), since the tables
  // cover them all.
  std::map<std::string, PointStatus> status;
  for (const RheologyPoint& p : study.points) status[p.id] = rheology_point_status(out / p.id, p);
  double total_work = 0.0, pending_work = 0.0;
  std::vector<const RheologyPoint*> pending;
  for (const RheologyPoint* p : selected) {
    total_work += particle_steps(*p);
    if (!status[p->id].done) {
      pending.push_back(p);
      pending_work += particle_steps(*p);
    }
  }
  if (options.list) {
    for (const RheologyPoint* p : selected) {
      const PointStatus& s = status[p->id];
      fmt::print("{:<34} {:>12} steps {:>10.3g} particle-steps  {}\n", p->id, p->scene->steps, particle_steps(*p),
                 s.done ? "done" : (s.damage.empty() ? "to do" : "to do: " + s.damage));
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
  // A damaged summary is kept aside, named, and its point recomputed from its checkpoint.
  for (const RheologyPoint* p : pending) {
    const PointStatus& s = status[p->id];
    if (s.damage.empty()) continue;
    const std::filesystem::path summary = out / p->id / "summary.json";
    const std::filesystem::path aside = out / p->id / "summary.json.damaged";
    std::filesystem::remove_all(aside);
    std::filesystem::rename(summary, aside);
    fmt::print(stderr, "rheology: point {}: {}; kept as {} and recomputed from its checkpoint\n", p->id, s.damage,
               aside.string());
  }

  const StudyRun run = run_study_points(
      study, pending, out, options.jobs, selected.size() - pending.size(), stop_on_signal.requested(),
      [&](const PointDone& d) {
        if (options.quiet) return;
        fmt::print(stderr, "rheology: {}/{} points done: {} in {:.1f} s ({:.3g} particle-steps/s); ETA {:.0f} s\n",
                   d.points_done, selected.size(), d.point->id, d.run.wall_seconds,
                   static_cast<double>(d.run.steps_taken) * static_cast<double>(d.point->scene->particles) /
                       std::max(d.run.wall_seconds, 1e-9),
                   d.remaining_seconds);
      },
      [](const RheologyPoint& point, const std::string& what) {
        fmt::print(stderr, "rheology: point {} failed: {}\n", point.id, what);
      });
  if (run.stopped) {
    fmt::print(stderr,
               "rheology: stopped; the running points wrote their checkpoints: run the same command to resume\n");
    throw Interrupted{};
  }
  if (!run.failures.empty()) {
    std::string all;
    for (const std::string& f : run.failures) all += "\n  " + f;
    throw std::runtime_error(fmt::format("{} of {} points failed:{}", run.failures.size(), pending.size(), all));
  }
  if (!options.quiet) {
    fmt::print(stderr, "rheology: {} points done; table {}\n", selected.size() - pending.size() + run.points_done,
               (out / "points.csv").string());
  }
}

}  // namespace

void add_rheology_command(CLI::App& app) {
  auto options = std::make_shared<Options>();
  auto* command = app.add_subcommand(
      "rheology", "Run a rheology study (suite/studies/README.md): every point a resumable run in its own folder");
  command->add_option("study", options->study, "study file (a scene file with a [study] table)")->required();
  command->add_option("--out", options->out, "output folder (default: the study's run.output)");
  command->add_option("--jobs", options->jobs, "points run side by side, one thread each (1..64)")
      ->transform(integer_in("--jobs", 1, 64));
  command->add_option("--only", options->only, "run only the points whose id matches this regular expression");
  command->add_flag("--list", options->list, "list the points, their cost and which are done; run nothing");
  command->add_flag("--quiet", options->quiet, "no progress lines");
  command->callback([options] { run_study(*options); });
}

}  // namespace shearbench::cli
