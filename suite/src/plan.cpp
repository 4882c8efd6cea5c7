#include <shearbench/suite/plan.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/suite/stability.hpp>

namespace shearbench {

std::vector<BenchmarkRow> read_benchmark_table(const std::filesystem::path& path) {
  std::vector<BenchmarkRow> rows;
  std::ifstream file(path);
  if (!file) return rows;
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

namespace {

struct Choice {
  std::string kernel;
  int threads = 1;
  double rate = 0.0;
  const BenchmarkRow* row = nullptr;
};

// The measured point nearest the scene (in log N and phi), then the fastest
// registered kernel and thread count measured there.
std::optional<Choice> fastest_measured(const std::vector<BenchmarkRow>& rows, std::size_t particles, double phi,
                                       int max_threads, const std::optional<std::string>& only_kernel) {
  auto usable = [&](const BenchmarkRow& r) {
    if (r.mode != "full_step" || r.threads > max_threads) return false;
    if (only_kernel && r.kernel != *only_kernel) return false;
    const auto kernels = registered_kernels();
    return std::any_of(kernels.begin(), kernels.end(), [&](const KernelInfo& k) { return k.name == r.kernel; });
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

}  // namespace

Plan make_plan(const Scene& scene, const std::vector<BenchmarkRow>& benchmarks, const PlanRequest& request) {
  Plan plan;
  const bool collision = scene.kind == SceneKind::collision;
  const std::size_t particles = collision ? 2 : scene.shear.particles;
  const double phi = collision ? 0.0 : scene.shear.volume_fraction;
  const std::optional<std::string> kernel_request = request.kernel ? request.kernel : scene.kernel;
  const std::optional<int> thread_request = request.threads ? request.threads : scene.threads;
  const int max_threads = thread_request.value_or(request.available_threads);

  if (auto best = fastest_measured(benchmarks, particles, phi, max_threads, kernel_request)) {
    plan.kernel = best->kernel;
    plan.threads = thread_request.value_or(best->threads);
    plan.kernel_reason = fmt::format("{}{} on {} thread(s) is the fastest measured at N = {}, phi = {}: {:.3g} "
                                     "particle-steps/s",
                                     best->kernel, kernel_request ? " (requested)" : "", best->threads,
                                     best->row->particles, best->row->volume_fraction, best->rate);
    plan.seconds_per_step = static_cast<double>(particles) / best->rate;
    plan.timing_reason = fmt::format("N / ({:.3g} particle-steps/s measured at N = {}, phi = {})", best->rate,
                                     best->row->particles, best->row->volume_fraction);
  } else {
    // Without data: the oracle for small systems, else the first fast kernel.
    const auto kernels = registered_kernels();
    plan.kernel = kernel_request.value_or(
        particles <= 2000 || kernels.size() == 1 ? std::string("oracle") : std::string(kernels[1].name));
    plan.threads = thread_request.value_or(std::min(request.available_threads, find_kernel(plan.kernel).max_threads));
    plan.kernel_reason = kernel_request ? "requested (no benchmark data for it)"
                                        : "no benchmark data (run the main job to measure): default choice";
    plan.timing_reason = "no benchmark data";
  }
  const KernelInfo& kernel = find_kernel(plan.kernel);
  plan.threads = std::clamp(plan.threads, 1, kernel.max_threads);
  if (thread_request && *thread_request > kernel.max_threads) {
    throw std::invalid_argument(fmt::format("threads = {} is out of range for kernel '{}': it must be in [1, {}]",
                                            *thread_request, plan.kernel, kernel.max_threads));
  }
  plan.precision_reason = "every registered kernel runs in double";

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
    ratio = std::isinf(s.law.dashpot) ? 0.0 : std::sqrt(s.mass * s.law.stiffness) / s.law.dashpot;
    model = s.model;
    plan.lees_edwards = s.shear_rate != 0.0;
    plan.lees_edwards_reason = plan.lees_edwards ? fmt::format("sheared at gamma T_n = {}", s.shear_rate * s.spring_time())
                                                 : "no shear: plain periodic box (offset stays 0)";
    plan.stress_sampling = s.sample_every != 0;
    plan.sample_every = s.sample_every;
    plan.profile_bins = s.profile_bins;
  }
  if (collision) plan.lees_edwards_reason = "binary collision in an open box";
  const auto outcome = model == ContactModel::series ? reference::series_collision(ratio)
                                                     : reference::parallel_collision(ratio);
  plan.contact_time = outcome.contact_time;
  const double resolved_time = outcome.contact_time.value_or(std::numbers::pi / std::numbers::sqrt2);
  plan.steps_per_contact = resolved_time / plan.dt;
  // The harness's bound (suite/stability.hpp), in units of T_n: a binary
  // collision has one contact, a box the coordination expected at its phi.
  if (collision) {
    const ContactLaw law{1.0, ratio > 0.0 ? 1.0 / ratio : std::numeric_limits<double>::infinity(), 2.0};
    const StabilityLimit limit = stability_limit(model, law, 1.0, 1.0);
    plan.expected_coordination = limit.coordination;
    plan.stability_limit = limit.dt_max;
  } else {
    const StabilityLimit limit = stability_limit(scene.shear);
    plan.expected_coordination = limit.coordination;
    plan.stability_limit = limit.dt_max / scene.shear.spring_time();
  }
  if (plan.dt >= plan.stability_limit) {
    throw std::invalid_argument(fmt::format(
        "time step dt = {:.4g} T_n is above the stability limit {:.4g} T_n of leapfrog with the {} contact law and "
        "{} contacts per particle: it must be below it",
        plan.dt, plan.stability_limit, to_string(model), plan.expected_coordination));
  }
  if (plan.steps_per_contact < 20.0) {
    plan.warnings.push_back(fmt::format("a binary contact lasts only {:.1f} steps (T_c = {:.4g} T_n, dt = {:.4g} T_n); "
                                        "50 or more resolve it to about 1%",
                                        plan.steps_per_contact, resolved_time, plan.dt));
  }
  return plan;
}

}  // namespace shearbench
