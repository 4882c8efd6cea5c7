// Kernel performance (Google Benchmark): a full step (kick, drift, wrap, list
// maintenance, contact law with history, forces) and force-only evaluation, for
// every registered kernel, on pre-sheared boxes of several sizes and volume
// fractions, on 1 and 2 threads.
//
// Scene (issue 3): a = m = K = 1, T_n/T_r = 0.3, shear rate 1e-2 / T_n,
// dt = T_n / 50, double precision. Each box is first sheared for a strain of 0.2
// so that contacts and their histories are in steady growth, then every kernel
// starts from the same saved state.
//
// Usage: shearbench_bench [--sizes 108,10976,108000] [--fractions 0.3,0.5,0.6]
//                         [google benchmark flags, e.g. --benchmark_repetitions=3]

#include <algorithm>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/suite/collision.hpp>
#include <shearbench/suite/shear_run.hpp>

namespace shearbench {
namespace {

constexpr double kRatio = 0.3;
constexpr double kShearRate = 1e-2;
constexpr double kDt = 0.02;
constexpr std::uint64_t kPreshearSteps = 1000;
// The oracle's all-pairs neighbour search is O(N^2): it is benchmarked only up to this size.
constexpr std::size_t kOracleLimit = 20000;

ShearScene bench_scene(std::size_t particles, double phi, const std::string& kernel, int threads) {
  ShearScene scene;
  scene.particles = particles;
  scene.volume_fraction = phi;
  scene.law = {1.0, dashpot_for_ratio(kRatio), 2.0};
  scene.shear_rate = kShearRate;
  scene.dt = kDt;
  scene.steps = kPreshearSteps;
  scene.sample_every = kPreshearSteps;
  scene.packing_sweeps = particles > 20000 ? 10 : 50;
  scene.seed = 1;
  scene.kernel = kernel;
  scene.threads = threads;
  return scene;
}

// The kernel that prepares the pre-sheared states: the fastest registered one
// that is not the oracle, if there is one.
std::string preparing_kernel() {
  for (const char* name : {"cells-coloured", "aos", "soa", "simd"}) {
    for (const KernelInfo& info : registered_kernels()) {
      if (info.name == name) return name;
    }
  }
  return "oracle";
}

const SystemState& presheared_state(std::size_t particles, double phi) {
  static std::map<std::pair<std::size_t, double>, SystemState> cache;
  const auto key = std::make_pair(particles, phi);
  if (auto found = cache.find(key); found != cache.end()) return found->second;
  const std::string kernel = preparing_kernel();
  const ShearScene scene = bench_scene(particles, phi, kernel, find_kernel(kernel).max_threads);
  ShearRun run(scene, initial_shear_state(scene));
  run.advance(kPreshearSteps);
  return cache.emplace(key, run.state()).first->second;
}

enum class Mode { full_step, force_only };

void run_kernel(benchmark::State& state, const std::string& kernel, std::size_t particles, double phi, int threads,
                Mode mode) {
  const SystemState& start = presheared_state(particles, phi);
  const ShearScene scene = bench_scene(particles, phi, kernel, threads);
  auto k = make_kernel(kernel, scene.kernel_setup());
  if (mode == Mode::force_only && !k->supports_force_only()) {
    state.SkipWithError("no force-only evaluation");
    return;
  }
  k->load(start);
  // A long benchmark would shear the box far from the prepared state (dense
  // boxes stick and localise): restart from it every kRestartSteps, outside the
  // timed region, and count only what the timed steps did.
  constexpr int kRestartSteps = 1000;
  double updates = 0.0, rebuilds = 0.0;
  KernelCounters segment_start = k->counters();
  auto close_segment = [&] {
    const KernelCounters now = k->counters();
    updates += static_cast<double>(now.contact_updates - segment_start.contact_updates);
    rebuilds += static_cast<double>(now.rebuilds - segment_start.rebuilds);
  };
  int since_restart = 0;
  for (auto _ : state) {
    if (since_restart == kRestartSteps) {
      state.PauseTiming();
      close_segment();
      k->load(start);
      segment_start = k->counters();
      since_restart = 0;
      state.ResumeTiming();
    }
    if (mode == Mode::full_step) {
      k->step(false);
    } else {
      k->evaluate_forces();
    }
    ++since_restart;
  }
  close_segment();
  const auto iterations = static_cast<double>(state.iterations());
  const auto n = static_cast<double>(particles);
  using benchmark::Counter;
  state.counters["particle_steps_per_s"] = Counter(n * iterations, Counter::kIsRate);
  state.counters["contact_updates_per_s"] = Counter(updates, Counter::kIsRate);
  // Seconds per contact update (the console shows it scaled, e.g. "40ns").
  state.counters["time_per_contact"] = Counter(updates, Counter::kIsRate | Counter::kInvert);
  state.counters["contacts_per_particle"] = Counter(2.0 * updates / (iterations * n));
  state.counters["rebuilds_per_1000_steps"] =
      Counter(1000.0 * rebuilds / iterations);
  state.counters["particles"] = Counter(n);
  state.counters["phi"] = Counter(phi);
  state.counters["threads"] = Counter(threads);
}

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> values;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) values.push_back(std::stod(item));
  return values;
}

// Takes --sizes and --fractions out of argv before Google Benchmark sees it.
std::pair<std::vector<double>, std::vector<double>> take_scene_flags(int& argc, char** argv) {
  std::vector<double> sizes{108, 10976, 108000}, fractions{0.3, 0.5, 0.6};
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--sizes=", 0) == 0) {
      sizes = parse_list(arg.substr(8));
    } else if (arg.rfind("--fractions=", 0) == 0) {
      fractions = parse_list(arg.substr(12));
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  return {sizes, fractions};
}

}  // namespace
}  // namespace shearbench

int main(int argc, char** argv) {
  using namespace shearbench;
  const auto [sizes, fractions] = take_scene_flags(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("git_revision", SHEARBENCH_GIT_REVISION);
  benchmark::AddCustomContext("compiler", std::string("g++ ") + __VERSION__);
  benchmark::AddCustomContext("cxx_flags", SHEARBENCH_CXX_FLAGS);
  const char* bind = std::getenv("OMP_PROC_BIND");
  benchmark::AddCustomContext("omp_proc_bind", bind ? bind : "unset");
  benchmark::AddCustomContext("scene", fmt::format("T_n/T_r = {}, shear rate {} / T_n, dt = {} T_n, presheared {} "
                                                   "steps, double precision",
                                                   kRatio, kShearRate, kDt, kPreshearSteps));
  for (const KernelInfo& info : registered_kernels()) {
    for (const double size : sizes) {
      const auto particles = static_cast<std::size_t>(size);
      if (info.name == "oracle" && particles > kOracleLimit) continue;
      for (const double phi : fractions) {
        for (int threads = 1; threads <= std::min(2, info.max_threads); ++threads) {
          for (const Mode mode : {Mode::full_step, Mode::force_only}) {
            const std::string name = fmt::format("{}/{}/N={}/phi={}/threads={}",
                                                 mode == Mode::full_step ? "full_step" : "force_only", info.name,
                                                 particles, phi, threads);
            const std::string kernel(info.name);
            benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& state) {
              run_kernel(state, kernel, particles, phi, threads, mode);
            })->UseRealTime()->Unit(benchmark::kMicrosecond)->MinTime(0.3);
          }
        }
      }
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
