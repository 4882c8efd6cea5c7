#pragma once
// What a scene will compute and why: the kernel and thread count (from measured
// benchmark data, not guesses), precision, whether Lees-Edwards is on, stress
// sampling, the time step against the contact time and the stability bound,
// and the expected time per step.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <shearbench/harness/memory_estimate.hpp>
#include <shearbench/formats/scene_file.hpp>

namespace shearbench {

// One row of results/benchmarks.csv (shearbench_reports.bench_report).
struct BenchmarkRow {
  std::string mode;  // full_step or force_only
  std::string kernel;
  std::size_t particles = 0;
  double volume_fraction = 0.0;
  int threads = 1;
  double particle_steps_per_second = 0.0;
};

// Throws std::invalid_argument naming the file when it does not exist or is
// not a readable regular file, and naming the line when a row cannot be read.
[[nodiscard]] std::vector<BenchmarkRow> read_benchmark_table(const std::filesystem::path& path);

// The measured table the planner chooses from, and how it was found.
struct BenchmarkTable {
  std::vector<BenchmarkRow> rows;
  std::optional<std::filesystem::path> path;  // empty: no table was found
  // Where the path came from ("--benchmarks", "SHEARBENCH_BENCHMARKS", "beside
  // the program"), or, with no table, every place that was looked in.
  std::string source;
};

inline constexpr const char* kBenchmarkTableVariable = "SHEARBENCH_BENCHMARKS";
// The file's name beside the program: the build copies the main job's
// results/benchmarks.csv there.
inline constexpr const char* kBenchmarkTableFile = "benchmarks.csv";

// The table, looked for in this order: `given` (a command-line flag), the
// environment variable SHEARBENCH_BENCHMARKS when set and not empty, then
// benchmarks.csv in `program_directory`. The first two must name a readable
// table (std::invalid_argument naming it and where it was named); the third
// may be absent, and then the result has no rows and `source` lists the places
// looked in, for the plan to state.
[[nodiscard]] BenchmarkTable find_benchmark_table(const std::optional<std::filesystem::path>& given,
                                                  const std::filesystem::path& program_directory);

struct Plan {
  std::string kernel;
  int threads = 1;
  std::string kernel_reason;
  std::vector<std::string> valid_kernels;  // those the choice was made among (the precision's)
  std::string precision = "double";        // of the chosen kernel's pair arithmetic
  std::string precision_request;           // double, float or auto, from the flag or the scene
  std::string precision_reason;
  bool lees_edwards = false;
  std::string lees_edwards_reason;
  bool stress_sampling = false;
  std::uint64_t sample_every = 0;
  std::size_t profile_bins = 0;
  double dt = 0.0;                         // [T_n]
  std::optional<double> contact_time;      // binary T_c [T_n]; empty when pairs stick
  double steps_per_contact = 0.0;          // T_c / dt (elastic T_c when pairs stick)
  double stability_limit = 0.0;            // largest stable dt [T_n]
  double expected_coordination = 0.0;      // used for the bound
  std::optional<double> seconds_per_step;  // expected, from the benchmark data
  // The table chosen from (find_benchmark_table), when the plan was made from one.
  std::optional<std::filesystem::path> benchmark_table;
  std::string benchmark_table_source;
  std::string timing_reason;
  std::vector<std::string> warnings;
  // Shear scenes: the memory the run will need (memory_estimate.hpp) and this
  // machine's; a scene that does not fit is refused by validate().
  std::optional<MemoryEstimate> memory;
  double machine_memory = 0.0;  // bytes
};

// The threads a plan may use on this machine: its hardware threads, at most 2
// (the most the benchmarks measure).
[[nodiscard]] int available_threads();

struct PlanRequest {
  std::optional<std::string> kernel{};  // overrides the choice
  std::optional<int> threads{};
  int available_threads = 2;
  // Overrides the scene's run.precision: double, float or auto. A requested
  // kernel without it runs at its own precision; with it, at its twin of that
  // precision (registry.hpp, kernel_at_precision).
  std::optional<std::string> precision{};
};

// Precision (the scene's run.precision, or the request's):
// - double or float: only kernels whose pair arithmetic has that precision;
// - auto: float (simd-float) only when the scene tolerates it, float_refusal()
//   is empty, and the fastest float kernel at the nearest measured point beats
//   the fastest double one by more than kFloatSpeedMargin; else double.
// The margin is above the spread of repeated benchmark medians on the shared
// machine (coefficients of variation 3 to 7 %): a float kernel measured within
// it is not known to be faster, and float costs accuracy.
inline constexpr double kFloatSpeedMargin = 1.10;

// Why the scene needs double, or empty when float is accurate enough: float
// pair arithmetic gives contact forces within ~2e-6 of double's (relative to
// the largest) and a restitution error floor of ~1e-4 in binary collisions. A
// collision scene measures e and T_c against the analytic curve, so the floor
// would be part of its result; a shear box's outputs are time averages of a
// chaotic flow, whose statistical errors are far above 2e-6.
[[nodiscard]] std::string float_refusal(const Scene& scene);

// Throws std::invalid_argument when an override names an unknown kernel, a
// precision other than double, float and auto or one the requested kernel has
// no twin in, and for a collision scene a thread count the kernel cannot use or
// a dt above the stability limit. A shear scene's values (its thread count and
// dt included) are not checked here but by validate() (shear_scene.hpp), once,
// on the scene with the planned kernel and threads.
[[nodiscard]] Plan make_plan(const Scene& scene, const std::vector<BenchmarkRow>& benchmarks,
                             const PlanRequest& request);
// The same from a table found by find_benchmark_table, which the plan names.
[[nodiscard]] Plan make_plan_from_table(const Scene& scene, const BenchmarkTable& table, const PlanRequest& request);

}  // namespace shearbench
