// Kernel performance (Google Benchmark): a full step (kick, drift, wrap, list
// maintenance, contact law with history, forces) and force-only evaluation, for
// every registered kernel, on pre-sheared boxes of several sizes and volume
// fractions, on 1 and 2 threads.
//
// Scene: a = m = K = 1, T_n/T_r = 0.3, shear rate 1e-2 / T_n,
// dt = T_n / 50, double precision. Each box is first sheared for a strain of 0.2
// so that contacts and their histories are in steady growth, then every kernel
// starts from the same saved state.
//
// With --phases, instead: phases/KERNEL/N=.../phi=.../threads=..., full steps
// with a stress sample every 10th step and the kernel's phase timers on
// (KernelSetup::time_phases), reporting each phase's seconds per step as the
// counters rebuild_s, pair_loop_s, net_forces_s, integration_s, sampling_s,
// barrier_s (per thread, the mean over threads; kernel.hpp KernelPhaseTimes).
// The other families run with the timers off.
//
// Every kernel runs its threads as KernelSetup::team says: adaptive (the
// default, as in the program: a 2-thread kernel runs its threads' work on one
// thread where it measures that faster; kernels/common/team_policy.hpp) or,
// with --team=parallel, always on its threads. The counter serial_step_share
// is the share of the timed steps that ran on one thread. Each kernel's first
// 64 steps are untimed (warm_up below), for every kernel and thread count.
//
// Usage: shearbench_bench [--sizes=108,10976,108000] [--fractions=0.3,0.5,0.6] [--features | --schemes | --phases]
//                         [--team=adaptive|parallel] [google benchmark flags, e.g. --benchmark_repetitions=3]

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <shearbench/build_info/build_facts.hpp>
#include <shearbench/build_info/git_revision.hpp>
#include <shearbench/kernels/registry.hpp>
#include <shearbench/io/openmp_defaults.hpp>
#include <shearbench/harness/collision.hpp>
#include <shearbench/harness/shear_run.hpp>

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
  scene.law = ContactLaw::from_ratio(1.0, kRatio, scene.mass, 2.0);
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
  for (const char* name : {"soa", "aos", "simd", "cells-coloured"}) {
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
  const CheckedShearScene scene =
      validate(bench_scene(particles, phi, kernel, std::min(2, find_kernel(kernel).max_threads)));
  ShearRun run(scene, initial_shear_state(scene));
  run.advance(kPreshearSteps);
  return cache.emplace(key, run.state()).first->second;
}

enum class Mode { full_step, force_only };

TeamMode team_mode = TeamMode::adaptive;  // --team

// A kernel's first steps after it is made, run untimed and uncounted, then the
// prepared state loaded again: the first touch of its buffers, the growth of
// its history tables, and the adaptive team's first choice (its first probe
// 16 steps in, and the one 16 steps after a switch), which a run pays once at
// its start. Google Benchmark makes a new kernel for each of its runs, and a
// run is a few hundred steps, so without this a benchmark would weigh that
// start 5 to 50 times as much as a study of 10^5 steps does. The policy
// outlives loads (common/team_policy.hpp): its later probes are timed.
constexpr int kWarmUpSteps = 64;

void warm_up(Kernel& kernel, const SystemState& start) {
  for (int s = 0; s < kWarmUpSteps; ++s) kernel.step(false);
  kernel.load(start);
}

void run_kernel(benchmark::State& state, const std::string& kernel, std::size_t particles, double phi, int threads,
                Mode mode, const ContactScheme& scheme = kPlainScheme) {
  const SystemState& start = presheared_state(particles, phi);
  const ShearScene scene = bench_scene(particles, phi, kernel, threads);
  KernelSetup setup = scene.kernel_setup();
  setup.scheme = scheme;
  setup.team = team_mode;
  auto k = make_kernel(kernel, setup);
  if (mode == Mode::force_only && !k->supports_force_only()) {
    state.SkipWithError("no force-only evaluation");
    return;
  }
  k->load(start);
  warm_up(*k, start);
  // A long benchmark would shear the box far from the prepared state (dense
  // boxes stick and localise): restart from it every kRestartSteps, outside the
  // timed region, and count only what the timed steps did.
  constexpr int kRestartSteps = 1000;
  double updates = 0.0, rebuilds = 0.0, serial_steps = 0.0;
  KernelCounters segment_start = k->counters();
  auto close_segment = [&] {
    const KernelCounters now = k->counters();
    updates += static_cast<double>(now.contact_updates - segment_start.contact_updates);
    rebuilds += static_cast<double>(now.rebuilds - segment_start.rebuilds);
    serial_steps += static_cast<double>(now.serial_steps - segment_start.serial_steps);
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
  state.counters["rebuilds_per_1000_steps"] = Counter(1000.0 * rebuilds / iterations);
  if (mode == Mode::full_step) state.counters["serial_step_share"] = Counter(serial_steps / iterations);
  state.counters["particles"] = Counter(n);
  state.counters["phi"] = Counter(phi);
  state.counters["threads"] = Counter(threads);
}

// The cost of each feature switched on and off, one kernel
// instantiation each: the contact model, Lees-Edwards shear, stress sampling
// every step against every 100 (through the harness), and all-pairs neighbour
// search against a neighbour list at small N.
struct FeatureCase {
  std::string feature;  // what is compared
  std::string variant;  // this side of the comparison
  std::string kernel;
  std::size_t particles;
  ContactModel model = ContactModel::series;
  double shear_rate = kShearRate;
  std::uint64_t sample_every = 0;  // 0: the kernel alone, no harness
  double skin = 0.3;
  bool force_only = false;  // same positions for both sides: the cost of the code alone
};

void run_feature(benchmark::State& state, const FeatureCase& c) {
  constexpr double phi = 0.5;
  ShearScene scene = bench_scene(c.particles, phi, c.kernel, 1);
  scene.model = c.model;
  scene.shear_rate = c.shear_rate;
  scene.skin = c.skin;
  // More steps than any benchmark run takes, yet a bound: the harness keeps
  // every stress sample, and its memory check refuses an unbounded run.
  constexpr std::uint64_t kStepBound = 10'000'000;
  scene.steps = kStepBound;
  scene.sample_every = c.sample_every;
  SystemState start = presheared_state(c.particles, phi);
  if (c.shear_rate < kShearRate) {
    // Without shear the box is plain periodic: keep only the velocities relative
    // to the mean flow, or the mean flow itself would collide across the
    // boundary (force-only: the positions, and so the list, stay the same).
    for (std::size_t i = 0; i < start.size(); ++i) start.velocity[i].x() -= kShearRate * start.position[i].z();
  }
  if (c.sample_every == 0) {
    auto kernel = make_kernel(c.kernel, scene.kernel_setup());
    kernel->load(start);
    int since_restart = 0;
    for (auto _ : state) {
      if (++since_restart == 1000) {
        state.PauseTiming();
        kernel->load(start);
        since_restart = 0;
        state.ResumeTiming();
      }
      if (c.force_only) {
        kernel->evaluate_forces();
      } else {
        kernel->step(false);
      }
    }
  } else {
    ShearRun run(validate(scene), start);
    for (auto _ : state) run.advance(run.step() + 1);
    if (run.step() >= kStepBound) state.SkipWithError("the run reached its step bound: the last steps did nothing");
  }
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(c.particles) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

std::vector<FeatureCase> feature_cases() {
  // Shear is compared at N ~ 1e4, where the pair loop (the only code the
  // unsheared instantiation changes) dominates and the list outgrows L2. The
  // third variant is the unsheared box with a shear rate so small (1e-200 / T_n:
  // offsets below 1e-190 a, far below the round-off of any position) that the
  // physics is the same, but a kernel takes its Lees-Edwards code: against
  // `unsheared`, the cost of that code alone.
  constexpr std::size_t kShearParticles = 10976;
  constexpr double kNegligibleShearRate = 1e-200;
  std::vector<FeatureCase> cases;
  for (const KernelInfo& info : registered_kernels()) {
    const std::string k(info.name);
    if (info.make(bench_scene(2048, 0.5, k, 1).kernel_setup())->supports_force_only()) {
      cases.push_back({"model", "series", k, 2048, ContactModel::series, kShearRate, 0, 0.3, true});
      cases.push_back({"model", "parallel", k, 2048, ContactModel::parallel, kShearRate, 0, 0.3, true});
      cases.push_back({"shear", "sheared", k, kShearParticles, ContactModel::series, kShearRate, 0, 0.3, true});
      cases.push_back({"shear", "unsheared", k, kShearParticles, ContactModel::series, 0.0, 0, 0.3, true});
      cases.push_back({"shear", "unsheared_via_sheared_code", k, kShearParticles, ContactModel::series,
                       kNegligibleShearRate, 0, 0.3, true});
    }
    cases.push_back({"sampling", "every_step", k, 2048, ContactModel::series, kShearRate, 1});
    cases.push_back({"sampling", "every_100", k, 2048, ContactModel::series, kShearRate, 100});
    cases.push_back({"neighbours_N108", k == "oracle" ? "all_pairs_every_step" : "list", k, 108, ContactModel::series,
                     kShearRate, 0, k == "oracle" ? 0.0 : 0.3});
  }
  cases.push_back({"neighbours_N108", "all_pairs_list", "oracle", 108, ContactModel::series, kShearRate, 0, 0.3});
  return cases;
}

// Full steps with the phase timers on, a stress sample every kSampleEvery
// steps; the counters are each phase's seconds per step.
void run_phases(benchmark::State& state, const std::string& kernel, std::size_t particles, double phi, int threads) {
  constexpr std::uint64_t kSampleEvery = 10;
  constexpr int kRestartSteps = 1000;  // as run_kernel: stay near the prepared state
  const SystemState& start = presheared_state(particles, phi);
  KernelSetup setup = bench_scene(particles, phi, kernel, threads).kernel_setup();
  setup.time_phases = true;
  setup.team = team_mode;
  auto k = make_kernel(kernel, setup);
  k->load(start);
  warm_up(*k, start);
  const KernelPhaseTimes warm = k->phase_times();  // phase times and counters are cumulative
  const std::uint64_t warm_serial_steps = k->counters().serial_steps;
  int since_restart = 0;
  std::uint64_t steps = 0;
  for (auto _ : state) {
    if (since_restart == kRestartSteps) {
      state.PauseTiming();
      k->load(start);  // phase times are cumulative over loads
      since_restart = 0;
      state.ResumeTiming();
    }
    k->step(++steps % kSampleEvery == 0);
    ++since_restart;
  }
  const KernelPhaseTimes phases = k->phase_times();
  using benchmark::Counter;
  state.counters["serial_step_share"] = Counter(static_cast<double>(k->counters().serial_steps - warm_serial_steps) /
                                                static_cast<double>(state.iterations()));
  for (const KernelPhase& phase : kKernelPhases) {
    state.counters[std::string(phase.name) + "_s"] =
        Counter(phases.*phase.seconds - warm.*phase.seconds, Counter::kAvgIterations);
  }
  state.counters["particle_steps_per_s"] =
      Counter(static_cast<double>(particles) * static_cast<double>(state.iterations()), Counter::kIsRate);
  state.counters["threads"] = Counter(threads);
}

// The phases family, one benchmark per kernel, size, fraction and thread count.
void register_phase_benchmarks(const std::vector<double>& sizes, const std::vector<double>& fractions) {
  for (const KernelInfo& info : registered_kernels()) {
    for (const double size : sizes) {
      const auto particles = static_cast<std::size_t>(size);
      if (info.name == "oracle" && particles > kOracleLimit) continue;
      for (const double phi : fractions) {
        for (int threads = 1; threads <= std::min(2, info.max_threads); ++threads) {
          const std::string name = fmt::format("phases/{}/N={}/phi={}/threads={}", info.name, particles, phi, threads);
          const std::string kernel(info.name);
          benchmark::RegisterBenchmark(
              name.c_str(), [=](benchmark::State& state) { run_phases(state, kernel, particles, phi, threads); })
              ->UseRealTime()
              ->Unit(benchmark::kMicrosecond)
              ->MinTime(0.3);
        }
      }
    }
  }
}

// Takes --phases and --team out of argv before Google Benchmark sees it.
bool take_run_flags(int& argc, char** argv) {
  bool phases = false;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--phases") {
      phases = true;
    } else if (arg.rfind("--team=", 0) == 0) {
      const std::string value = arg.substr(7);
      if (value == "adaptive") {
        team_mode = TeamMode::adaptive;
      } else if (value == "parallel") {
        team_mode = TeamMode::parallel;
      } else {
        std::fprintf(stderr, "shearbench_bench: --team = '%s' is not one of adaptive, parallel\n", value.c_str());
        std::exit(2);
      }
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  return phases;
}

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> values;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) values.push_back(std::stod(item));
  return values;
}

struct SceneFlags {
  std::vector<double> sizes{108, 10976, 108000};
  std::vector<double> fractions{0.3, 0.5, 0.6};
  bool features = false;
  bool schemes = false;
};

// Takes --sizes, --fractions, --features and --schemes out of argv before Google Benchmark sees it.
SceneFlags take_scene_flags(int& argc, char** argv) {
  SceneFlags flags;
  auto& [sizes, fractions, features, schemes] = flags;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--features") {
      features = true;
    } else if (arg == "--schemes") {
      schemes = true;
    } else if (arg.rfind("--sizes=", 0) == 0) {
      sizes = parse_list(arg.substr(8));
    } else if (arg.rfind("--fractions=", 0) == 0) {
      fractions = parse_list(arg.substr(12));
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  return flags;
}

// The Google Benchmark flags of this run as one line, for the JSON's context: a
// report says from it how the numbers were taken (repetitions, random
// interleaving), which the output's order does not show (the library writes a
// benchmark's repetitions together even when it ran them interleaved).
std::string benchmark_arguments(int argc, char** argv) {
  std::string joined;
  for (int i = 1; i < argc; ++i) {
    if (i > 1) joined += ' ';
    joined += argv[i];
  }
  return joined;
}

// The OpenMP settings of this run (openmp_defaults.hpp): one context entry
// per variable, "VALUE (user|default)" or "unset", and the whole as one line.
void add_openmp_context() {
  const OpenMPEnvironment& environment = openmp_environment();
  for (const OpenMPSetting& s : environment.settings) {
    benchmark::AddCustomContext(s.variable,
                                s.value ? fmt::format("{} ({})", *s.value, to_string(s.source)) : std::string("unset"));
  }
  benchmark::AddCustomContext("openmp", describe(environment));
}

}  // namespace
}  // namespace shearbench

int main(int argc, char** argv) {
  using namespace shearbench;
  // First: libgomp has read its environment already; this may re-execute the program once.
  apply_openmp_defaults(argv, "shearbench_bench");
  const std::string arguments = benchmark_arguments(argc, argv);  // before the suite's flags are taken out
  const bool phases = take_run_flags(argc, argv);
  const auto [sizes, fractions, features, schemes] = take_scene_flags(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("git_revision", shearbench::git_revision());
  benchmark::AddCustomContext("compiler", std::string("g++ ") + __VERSION__);
  benchmark::AddCustomContext("cxx_flags", shearbench::cxx_flags());
  add_openmp_context();
  benchmark::AddCustomContext("team", team_mode == TeamMode::adaptive ? "adaptive" : "parallel");
  benchmark::AddCustomContext("benchmark_arguments", arguments);
  benchmark::AddCustomContext("scene", fmt::format("T_n/T_r = {}, shear rate {} / T_n, dt = {} T_n, presheared {} "
                                                   "steps, double precision",
                                                   kRatio, kShearRate, kDt, kPreshearSteps));
  if (features) {
    for (const FeatureCase& c : feature_cases()) {
      const std::string name = fmt::format("feature/{}/{}/{}/N={}", c.feature, c.variant, c.kernel, c.particles);
      benchmark::RegisterBenchmark(name.c_str(), [c](benchmark::State& state) { run_feature(state, c); })
          ->UseRealTime()
          ->Unit(benchmark::kMicrosecond)
          ->MinTime(0.3);
    }
  }
  // The cost of every contact scheme on every kernel that implements
  // it, full steps of the main benchmark's scene at N ~ 1e4, phi = 0.6, one thread.
  for (const KernelInfo& info : registered_kernels()) {
    if (!schemes) break;
    for (const NamedScheme& named : kContactSchemes) {
      if (!implements(info, named.scheme)) continue;
      constexpr std::size_t kParticles = 10976;
      constexpr double kPhi = 0.6;
      const std::string name =
          fmt::format("scheme/{}/{}/N={}/phi={}/threads=1", info.name, named.name, kParticles, kPhi);
      const std::string kernel(info.name);
      const ContactScheme scheme = named.scheme;
      benchmark::RegisterBenchmark(
          name.c_str(),
          [=](benchmark::State& state) { run_kernel(state, kernel, kParticles, kPhi, 1, Mode::full_step, scheme); })
          ->UseRealTime()
          ->Unit(benchmark::kMicrosecond)
          ->MinTime(0.3);
    }
  }
  if (phases) register_phase_benchmarks(sizes, fractions);
  for (const KernelInfo& info : registered_kernels()) {
    if (features || schemes || phases) break;
    for (const double size : sizes) {
      const auto particles = static_cast<std::size_t>(size);
      if (info.name == "oracle" && particles > kOracleLimit) continue;
      for (const double phi : fractions) {
        for (int threads = 1; threads <= std::min(2, info.max_threads); ++threads) {
          for (const Mode mode : {Mode::full_step, Mode::force_only}) {
            const std::string name =
                fmt::format("{}/{}/N={}/phi={}/threads={}", mode == Mode::full_step ? "full_step" : "force_only",
                            info.name, particles, phi, threads);
            const std::string kernel(info.name);
            benchmark::RegisterBenchmark(
                name.c_str(),
                [=](benchmark::State& state) { run_kernel(state, kernel, particles, phi, threads, mode); })
                ->UseRealTime()
                ->Unit(benchmark::kMicrosecond)
                ->MinTime(0.3);
          }
        }
      }
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
