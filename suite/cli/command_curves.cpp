// `shearbench curves`: the analytic binary-collision curves (Figs. 1 and 2).

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <memory>
#include <vector>

#include <fmt/format.h>

#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/io/atomic_file.hpp>
#include <shearbench/io/validate.hpp>

#include "commands.hpp"
#include "integer_option.hpp"
#include "curve_table.hpp"
#include "scene_options.hpp"

namespace shearbench::cli {

CurveRange default_curve_range(ContactModel model) {
  return model == ContactModel::series ? CurveRange{0.0, 0.6, 601} : CurveRange{0.0, 4.0, 801};
}

std::string analytic_curve_csv(ContactModel model, const CurveRange& range) {
  require_range("minimum ratio", range.min_ratio, 0.0, 1e12);
  require_range("maximum ratio", range.max_ratio, range.min_ratio, 1e12, /*lower_open=*/true);
  if (range.points < 2)
    throw std::invalid_argument(fmt::format("points = {} is out of range: it must be at least 2", range.points));
  const double critical =
      model == ContactModel::series ? reference::series_critical_ratio() : reference::parallel_critical_ratio();
  std::vector<double> ratios;
  for (int k = 0; k < range.points; ++k) {
    ratios.push_back(range.min_ratio + (range.max_ratio - range.min_ratio) * k / (range.points - 1));
  }
  if (critical > range.min_ratio && critical < range.max_ratio) {
    ratios.push_back(critical);
    std::sort(ratios.begin(), ratios.end());
  }
  // Header first, no comment lines (pandas, gnuplot): the units are in
  // reference/PHYSICS.md section 8, the critical ratio is the row where sticks flips.
  std::string csv = "ratio,contact_time,restitution,sticks\n";
  for (const double ratio : ratios) {
    const auto outcome =
        model == ContactModel::series ? reference::series_collision(ratio) : reference::parallel_collision(ratio);
    csv += fmt::format("{:.12g},{:.15g},{:.15g},{}\n", ratio, outcome.contact_time.value_or(NAN), outcome.restitution,
                       outcome.sticks() ? 1 : 0);
  }
  return csv;
}

void add_curves_command(CLI::App& app) {
  struct Options {
    ContactModel model = ContactModel::series;
    std::optional<double> min_ratio, max_ratio;
    std::optional<int> points;
    std::optional<std::string> out;  // absent: standard output
  };
  auto options = std::make_shared<Options>();
  auto* command = app.add_subcommand("curves",
                                     "Write the analytic contact time T_c/T_n and restitution e against "
                                     "T_n/T_r as CSV (the paper's Figs. 1 and 2)");
  add_model_option(*command, options->model);
  command->add_option("--min-ratio", options->min_ratio, "Smallest T_n/T_r (default 0)");
  command->add_option("--max-ratio", options->max_ratio, "Largest T_n/T_r (default 0.6 series, 4 parallel)");
  command->add_option("--points", options->points, "Number of evenly spaced ratios (default 601 series, 801 parallel)")
      ->transform(int_in("points", 2));
  command->add_option("--out", options->out, "Write to this file (atomically) instead of standard output");
  command->callback([options] {
    CurveRange range = default_curve_range(options->model);
    if (options->min_ratio) range.min_ratio = *options->min_ratio;
    if (options->max_ratio) range.max_ratio = *options->max_ratio;
    if (options->points) range.points = *options->points;
    const std::string csv = analytic_curve_csv(options->model, range);
    if (!options->out) {
      fmt::print("{}", csv);
    } else {
      require_output_path("--out", *options->out);
      write_file_atomically(*options->out, csv);
    }
  });
}

}  // namespace shearbench::cli
