#pragma once
// --benchmarks TABLE for the commands that plan a run (shear, plan, run), and
// how a plan names the table it was made from (runs/plan.hpp,
// find_benchmark_table: the flag, SHEARBENCH_BENCHMARKS, benchmarks.csv beside
// the program).

#include <filesystem>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <shearbench/runs/plan.hpp>

namespace shearbench::cli {

inline CLI::Option* add_benchmarks_option(CLI::App& command, std::optional<std::string>& table) {
  return command.add_option(
      "--benchmarks", table,
      fmt::format("Benchmark table the planner chooses from (must exist); default: ${} when set, else {} beside "
                  "the program (the build copies the main job's results/benchmarks.csv there)",
                  kBenchmarkTableVariable, kBenchmarkTableFile));
}

[[nodiscard]] inline std::optional<std::filesystem::path> benchmark_table_flag(
    const std::optional<std::string>& table) {
  if (!table) return std::nullopt;
  return std::filesystem::path(*table);
}

// "table PATH (SOURCE)", or the plan's statement that it had none.
[[nodiscard]] inline std::string describe_benchmark_table(const Plan& plan) {
  return plan.benchmark_table ? fmt::format("table {}, {}", plan.benchmark_table->string(), plan.benchmark_table_source)
                              : plan.benchmark_table_source;
}

}  // namespace shearbench::cli
