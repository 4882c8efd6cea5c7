// `shearbench analyse FILE.csv`: the suite's statistics of each column of a CSV
// (analysis/statistics.hpp, reference/PHYSICS.md section 10): the mean, its
// blocking standard error and whether the blocking converged, the integrated
// autocorrelation time, and with --steady-state the MSER-5 cut the rheology
// study applies first. What the reports use instead of a port of their own.

#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <shearbench/analysis/statistics.hpp>
#include <shearbench/formats/numeric_csv.hpp>

#include "commands.hpp"

namespace shearbench::cli {
namespace {

struct Options {
  std::string file;
  std::vector<std::string> columns;  // empty: every column
  bool steady_state = false;
  bool json = false;
};

nlohmann::json analysis_json(std::span<const double> values, bool steady_state) {
  nlohmann::json out = nlohmann::json::object();
  std::size_t cut = 0;
  if (steady_state) {
    cut = shearbench::steady_state_start(values);
    out["steady_state_start"] = cut;
  }
  const SeriesEstimate e = estimate_mean(values.subspan(cut));
  out["samples"] = e.samples;
  out["mean"] = e.mean;
  out["variance"] = e.variance;
  out["standard_error"] = e.standard_error;
  out["block_length"] = e.block_length;
  out["converged"] = e.converged;
  out["autocorrelation_time"] = e.autocorrelation_time;
  return out;
}

void analyse(const Options& o) {
  const std::vector<NumericColumn> columns = read_numeric_csv(o.file);
  std::vector<const NumericColumn*> chosen;
  if (o.columns.empty()) {
    for (const NumericColumn& c : columns) chosen.push_back(&c);
  }
  for (const std::string& name : o.columns) {
    const NumericColumn* found = nullptr;
    for (const NumericColumn& c : columns) found = c.name == name ? &c : found;
    if (!found) {
      std::string names;
      for (const NumericColumn& c : columns) names += (names.empty() ? "" : ", ") + c.name;
      throw std::invalid_argument(fmt::format("--column {}: {} has no such column (it has {})", name, o.file, names));
    }
    chosen.push_back(found);
  }
  nlohmann::json result = nlohmann::json::object();
  for (const NumericColumn* c : chosen) {
    try {
      result[c->name] = analysis_json(c->values, o.steady_state);
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument(fmt::format("{}, column '{}': {}", o.file, c->name, error.what()));
    }
  }
  if (o.json) {
    fmt::print("{}\n", nlohmann::json{{"file", o.file}, {"columns", result}}.dump(2));
    return;
  }
  fmt::print("{:<24} {:>8} {:>8} {:>16} {:>12} {:>9} {:>8}\n", "column", "cut", "samples", "mean", "std. error",
             "converged", "tau");
  for (const NumericColumn* c : chosen) {
    const nlohmann::json& r = result[c->name];
    fmt::print("{:<24} {:>8} {:>8} {:>16.9g} {:>12.4g} {:>9} {:>8.3g}\n", c->name,
               o.steady_state ? fmt::format("{}", r["steady_state_start"].get<std::size_t>()) : std::string("-"),
               r["samples"].get<std::size_t>(), r["mean"].get<double>(), r["standard_error"].get<double>(),
               r["converged"].get<bool>() ? "yes" : "no", r["autocorrelation_time"].get<double>());
  }
}

}  // namespace

void add_analyse_command(CLI::App& app) {
  auto options = std::make_shared<Options>();
  auto* command = app.add_subcommand(
      "analyse", "The suite's statistics of each column of a CSV: mean, blocking standard error, autocorrelation time");
  command->add_option("file", options->file, "CSV file, header first (a column ends at its first empty field)")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("--column", options->columns, "Analyse this column (repeatable); default: every column");
  command->add_flag("--steady-state", options->steady_state,
                    "Cut each series at its MSER-5 steady-state start first (the rule of `shearbench rheology`)");
  command->add_flag("--json", options->json,
                    "Print JSON: {\"file\", \"columns\": {NAME: {samples, mean, variance, standard_error, "
                    "block_length, converged, autocorrelation_time[, steady_state_start]}}}");
  command->callback([options] { analyse(*options); });
}

}  // namespace shearbench::cli
