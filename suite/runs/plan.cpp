#include <shearbench/runs/plan.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/kernels/registry.hpp>
#include <shearbench/io/read_file.hpp>
#include <shearbench/io/validate.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/harness/stability.hpp>

namespace shearbench {

std::vector<BenchmarkRow> read_benchmark_table(const std::filesystem::path& path) {
  std::vector<BenchmarkRow> rows;
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw std::invalid_argument(
        fmt::format("benchmark table {} {}: give an existing benchmarks.csv (the main job "
                    "writes results/benchmarks.csv)",
                    path.string(), std::filesystem::exists(path, error) ? "is not a regular file" : "does not exist"));
  }
  std::istringstream file(read_file_whole(path, "benchmark table"));
  std::string line;
  std::getline(file, line);  // header
  for (int number = 2; std::getline(file, line); ++number) {
    if (line.empty()) continue;
    std::stringstream fields(line);
    std::vector<std::string> f;
    for (std::string field; std::getline(fields, field, ',');) f.push_back(field);
    try {
      if (f.size() < 6) throw std::invalid_argument("too few fields");
      rows.push_back({f[0], f[1], std::stoul(f[2]), std::stod(f[3]), std::stoi(f[4]), std::stod(f[5])});
    } catch (const std::exception&) {
      throw std::invalid_argument(fmt::format("{}:{}: not a benchmark row: {}", path.string(), number, line));
    }
  }
  return rows;
}

int available_threads() { return static_cast<int>(std::max(1u, std::min(2u, std::thread::hardware_concurrency()))); }

BenchmarkTable find_benchmark_table(const std::optional<std::filesystem::path>& given,
                                    const std::filesystem::path& program_directory) {
  const auto named = [](const std::filesystem::path& path, std::string source) {
    try {
      return BenchmarkTable{read_benchmark_table(path), path, std::move(source)};
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument(fmt::format("{} (named by {})", error.what(), source));
    }
  };
  if (given) return named(*given, "--benchmarks");
  const char* variable = std::getenv(kBenchmarkTableVariable);
  if (variable && *variable) return named(variable, kBenchmarkTableVariable);
  const std::filesystem::path beside = program_directory / kBenchmarkTableFile;
  std::error_code error;
  if (!program_directory.empty() && std::filesystem::is_regular_file(beside, error))
    return {read_benchmark_table(beside), beside, "beside the program"};
  return {{},
          std::nullopt,
          fmt::format(
              "no benchmark table: none given by --benchmarks or {}, and {} does not exist", kBenchmarkTableVariable,
              program_directory.empty() ? std::string("the program's folder is unknown, so benchmarks.csv beside it")
                                        : beside.string())};
}

namespace {

struct Choice {
  std::string kernel;
  int threads = 1;
  double rate = 0.0;
  const BenchmarkRow* row = nullptr;
};

bool contains(const std::vector<std::string>& names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// The registered kernels whose pair arithmetic is in `precision`, or all of
// them for "any", in registration order.
std::vector<std::string> kernels_at(std::string_view precision) {
  std::vector<std::string> names;
  for (const KernelInfo& k : registered_kernels()) {
    if (precision == "any" || k.precision == precision) names.emplace_back(k.name);
  }
  return names;
}

// The measured point nearest the scene (in log N and phi), then the fastest
// of the `valid` kernels and thread counts measured there.
std::optional<Choice> fastest_measured(const std::vector<BenchmarkRow>& rows, std::size_t particles, double phi,
                                       int max_threads, const std::vector<std::string>& valid) {
  auto usable = [&](const BenchmarkRow& r) {
    return r.mode == "full_step" && r.threads <= max_threads && contains(valid, r.kernel);
  };
  auto distance = [&](const BenchmarkRow& r) {
    return std::fabs(std::log(static_cast<double>(r.particles) / static_cast<double>(particles))) +
           4.0 * std::fabs(r.volume_fraction - phi);
  };
  const BenchmarkRow* nearest = nullptr;
  for (const auto& r : rows) {
    if (usable(r) && (!nearest || distance(r) < distance(*nearest))) nearest = &r;
  }
  if (!nearest) return std::nullopt;
  Choice best;
  for (const auto& r : rows) {
    if (usable(r) && r.particles == nearest->particles && r.volume_fraction == nearest->volume_fraction &&
        r.particle_steps_per_second > best.rate) {
      best = {r.kernel, r.threads, r.particle_steps_per_second, &r};
    }
  }
  return best;
}

std::string describe(const Choice& c) {
  return fmt::format("{} on {} thread(s), {:.3g} particle-steps/s at N = {}, phi = {}", c.kernel, c.threads, c.rate,
                     c.row->particles, c.row->volume_fraction);
}

// Without benchmark data: the oracle for small systems, else the first fast kernel.
std::string default_kernel(const std::vector<std::string>& valid, std::size_t particles) {
  if (contains(valid, "oracle") && (particles <= 2000 || valid.size() == 1)) return "oracle";
  for (const auto& k : valid) {
    if (k != "oracle") return k;
  }
  return valid.front();
}

}  // namespace

std::string float_refusal(const Scene& scene) {
  if (scene.kind == SceneKind::collision) {
    return "a binary collision measures e and T_c against the analytic curve, and float's restitution error "
           "floor (~1e-4 relative) would be part of that result";
  }
  return {};
}

Plan make_plan(const Scene& scene, const std::vector<BenchmarkRow>& benchmarks, const PlanRequest& request) {
  Plan plan;
  const bool collision = scene.kind == SceneKind::collision;
  const std::size_t particles = collision ? 2 : scene.shear.particles;
  const double phi = collision ? 0.0 : scene.shear.volume_fraction;
  const std::optional<std::string> kernel_request = request.kernel ? request.kernel : scene.kernel;
  const std::optional<int> thread_request = request.threads ? request.threads : scene.threads;
  const int max_threads = thread_request.value_or(request.available_threads);

  // The precision asked for, and by whom: a flag over a requested kernel's own
  // over the scene's run.precision.
  std::string precision = scene.precision;
  std::string asked_by = fmt::format("the scene's run.precision = \"{}\"", scene.precision);
  if (request.precision) {
    precision = *request.precision;
    asked_by = fmt::format("--precision {}", precision);
  } else if (request.kernel) {
    precision = std::string(find_kernel(*request.kernel).precision);
    asked_by = fmt::format("that of the requested kernel '{}'", *request.kernel);
  }
  if (precision != "double" && precision != "float" && precision != "auto") {
    throw std::invalid_argument(
        fmt::format("precision = '{}' is not allowed: it must be one of double, float, auto", precision));
  }
  plan.precision_request = precision;
  const std::string refusal = float_refusal(scene);

  std::optional<std::string> only_kernel;
  if (kernel_request) {
    // A kernel pinned in the scene with precision auto decides the precision.
    if (precision == "auto") {
      precision = std::string(find_kernel(*kernel_request).precision);
      asked_by = fmt::format("auto, with the kernel '{}' pinned: its own", *kernel_request);
    }
    only_kernel = kernel_at_precision(*kernel_request, precision);
    plan.valid_kernels = {*only_kernel};
  } else if (precision == "auto") {
    plan.valid_kernels = kernels_at(refusal.empty() ? "any" : "double");
  } else {
    plan.valid_kernels = kernels_at(precision);
    if (plan.valid_kernels.empty()) {
      throw std::invalid_argument(
          fmt::format("precision = {}: no registered kernel computes in {}", precision, precision));
    }
  }

  std::optional<Choice> best = fastest_measured(benchmarks, particles, phi, max_threads, plan.valid_kernels);
  if (precision == "auto") {
    if (!refusal.empty()) {
      plan.precision_reason = fmt::format("auto: double, because {}", refusal);
    } else {
      const auto doubles = kernels_at("double");
      const std::optional<Choice> best_double = fastest_measured(benchmarks, particles, phi, max_threads, doubles);
      const bool float_best = best && find_kernel(best->kernel).precision == "float";
      if (float_best && best_double && best->rate <= kFloatSpeedMargin * best_double->rate) {
        plan.precision_reason = fmt::format(
            "auto: double; the fastest float kernel ({}) is not more than {:.2f}x the fastest double one ({})",
            describe(*best), kFloatSpeedMargin, describe(*best_double));
        best = best_double;
      } else if (float_best) {
        plan.precision_reason = fmt::format(
            "auto: float; {} is {:.2f}x the fastest double kernel{}, and float is accurate enough: a shear box's "
            "stresses are time averages of a chaotic flow, with statistical errors far above float's ~2e-6 "
            "relative force error",
            describe(*best), best_double ? best->rate / best_double->rate : 0.0,
            best_double ? fmt::format(" ({})", describe(*best_double)) : std::string(" (none measured)"));
      } else {
        plan.precision_reason =
            best ? fmt::format("auto: double; a double kernel is the fastest measured ({})", describe(*best))
                 : std::string("auto: double; no benchmark data shows a float kernel faster");
      }
      // Without data, or with double the faster: only double kernels remain valid.
      if (!best || find_kernel(best->kernel).precision == "double") plan.valid_kernels = doubles;
    }
  } else {
    plan.precision_reason = fmt::format("{}: only {} kernels considered", asked_by, precision);
  }

  if (best) {
    plan.kernel = best->kernel;
    plan.threads = thread_request.value_or(best->threads);
    plan.kernel_reason =
        kernel_request
            ? fmt::format("requested ({}), measured at N = {}, phi = {}: {:.3g} particle-steps/s on {} thread(s)",
                          *kernel_request, best->row->particles, best->row->volume_fraction, best->rate, best->threads)
            : fmt::format(
                  "{} on {} thread(s) is the fastest {} kernel measured at N = {}, phi = {}: {:.3g} "
                  "particle-steps/s",
                  best->kernel, best->threads, find_kernel(best->kernel).precision, best->row->particles,
                  best->row->volume_fraction, best->rate);
    plan.seconds_per_step = static_cast<double>(particles) / best->rate;
    plan.timing_reason = fmt::format("N / ({:.3g} particle-steps/s measured at N = {}, phi = {})", best->rate,
                                     best->row->particles, best->row->volume_fraction);
  } else {
    plan.kernel = only_kernel.value_or(default_kernel(plan.valid_kernels, particles));
    plan.threads = thread_request.value_or(std::min(request.available_threads, find_kernel(plan.kernel).max_threads));
    plan.kernel_reason = kernel_request ? "requested (no benchmark data for it)"
                                        : "no benchmark data (run the main job to measure): default choice";
    plan.timing_reason = "no benchmark data";
  }
  plan.precision = std::string(find_kernel(plan.kernel).precision);
  const KernelInfo& kernel = find_kernel(plan.kernel);
  // A requested count is kept as asked: the scene validator (shear_scene.hpp)
  // checks it against the kernel, once, for a shear scene; a collision scene
  // has no validator of its own, so its request is checked here.
  if (thread_request) {
    plan.threads = *thread_request;
    if (collision) require_thread_count(kernel, plan.threads);
  } else {
    plan.threads = std::clamp(plan.threads, 1, kernel.max_threads);
  }

  // Time step against the contact and the stability bound, in units of T_n.
  double ratio = 0.0;
  ContactModel model = ContactModel::series;
  if (collision) {
    plan.dt = scene.collision.dt;
    ratio = scene.collision.ratio;
    model = scene.collision.model;
  } else {
    const ShearScene& s = scene.shear;
    plan.dt = s.dt / s.spring_time();
    ratio = s.law.ratio(s.mass);
    model = s.model;
    plan.lees_edwards = s.shear_rate != 0.0;
    plan.lees_edwards_reason = plan.lees_edwards
                                   ? fmt::format("sheared at gamma T_n = {}", s.shear_rate * s.spring_time())
                                   : "no shear: plain periodic box (offset stays 0)";
    plan.stress_sampling = s.sample_every != 0;
    plan.sample_every = s.sample_every;
    plan.profile_bins = s.profile_bins;
  }
  if (collision) plan.lees_edwards_reason = "binary collision in an open box";
  const auto outcome =
      model == ContactModel::series ? reference::series_collision(ratio) : reference::parallel_collision(ratio);
  plan.contact_time = outcome.contact_time;
  const double resolved_time = outcome.contact_time.value_or(std::numbers::pi / std::numbers::sqrt2);
  plan.steps_per_contact = resolved_time / plan.dt;
  // The harness's bound (shearbench/harness/stability.hpp), in units of T_n: a binary
  // collision has one contact, a box the coordination expected at its phi.
  if (collision) {
    const ContactLaw law = ContactLaw::from_ratio(1.0, ratio, 1.0, 2.0);
    const StabilityLimit limit = stability_limit(model, law, 1.0, 1.0);
    plan.expected_coordination = limit.coordination;
    plan.stability_limit = limit.dt_max;
  } else {
    const StabilityLimit limit = stability_limit(scene.shear);
    plan.expected_coordination = limit.coordination;
    plan.stability_limit = limit.dt_max / scene.shear.spring_time();
  }
  // A shear scene's step is checked against the bound by the scene validator
  // (require_stable_time_step), once; a collision's only here.
  if (collision && plan.dt >= plan.stability_limit) {
    throw std::invalid_argument(fmt::format(
        "time step dt = {} T_n is out of range: it must be below the stability limit {:.6g} T_n of leapfrog with "
        "the {} contact law and {} contact per particle",
        format_value(plan.dt), plan.stability_limit, to_string(model), plan.expected_coordination));
  }
  if (!collision) {
    plan.memory = estimate_memory(scene.shear);
    plan.machine_memory = machine_memory();
    for (const std::string& warning : shear_regime_warnings(scene.shear)) plan.warnings.push_back(warning);
  }
  if (plan.steps_per_contact < 20.0) {
    plan.warnings.push_back(
        fmt::format("a binary contact lasts only {:.1f} steps (T_c = {:.4g} T_n, dt = {:.4g} T_n); "
                    "50 or more resolve it to about 1%",
                    plan.steps_per_contact, resolved_time, plan.dt));
  }
  return plan;
}

Plan make_plan_from_table(const Scene& scene, const BenchmarkTable& table, const PlanRequest& request) {
  Plan plan = make_plan(scene, table.rows, request);
  plan.benchmark_table = table.path;
  plan.benchmark_table_source = table.source;
  return plan;
}

}  // namespace shearbench
