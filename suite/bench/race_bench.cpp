// The cost of each way of avoiding write races in the contact pass, measured on
// one real contact list: benchmark-only variants of the pair-force accumulation
// (race_variants/include/shearbench/race_variants/pair_accumulation.hpp) side by
// side on 1 and 2 threads.
//
// Scene: the benchmark scene of kernel_bench.cpp (a = m = K = 1, T_n/T_r = 0.3,
// shear rate 1e-2 / T_n, dt = T_n / 50, sheared for 1000 steps from the packing
// by `soa`), N = 10976 and phi = 0.6 unless --particles / --phi say otherwise.
// The particles are sorted by cells of width r0 + skin, z-major, as the list
// kernels store them, and the state's contacts become a half list under the
// lower storage index.
//
// Before anything is timed every variant's result is checked against the
// serial reference on 1 and 2 threads (race_variants::check_variants: every
// pair's new f bitwise, the net forces bitwise where the variant keeps the
// reference's summation order and within 1e-12 of the largest net force
// otherwise, no_third_law bitwise between 1 and 2 threads). A failed check
// exits with status 1 and nothing is timed; --verify-only stops after the
// checks. tests/kernel_race_test.cpp runs the same checks on a small box.
//
// Usage: shearbench_race_bench [--particles=10976] [--phi=0.6] [--verify-only]
//                              [google benchmark flags, e.g. --benchmark_repetitions=3]

#include <cstdio>
#include <string>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <shearbench/build_info/git_revision.hpp>
#include <shearbench/io/openmp_defaults.hpp>
#include <shearbench/harness/collision.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/race_variants/pair_accumulation.hpp>

namespace shearbench {
namespace {

using race_variants::ContactScene;
using race_variants::PassResult;
using race_variants::Variant;
using race_variants::Workspace;

// kernel_bench.cpp's scene (bench_scene there), prepared by soa on 2 threads.
ShearScene bench_scene(std::size_t particles, double phi) {
  ShearScene scene;
  scene.particles = particles;
  scene.volume_fraction = phi;
  scene.law = ContactLaw::from_ratio(1.0, 0.3, scene.mass, 2.0);
  scene.shear_rate = 1e-2;
  scene.dt = 0.02;
  scene.steps = 1000;
  scene.sample_every = 1000;
  scene.packing_sweeps = particles > 20000 ? 10 : 50;
  scene.seed = 1;
  scene.kernel = "soa";
  scene.threads = 2;
  return scene;
}

ContactScene contact_scene(std::size_t particles, double phi) {
  const CheckedShearScene scene = validate(bench_scene(particles, phi));
  ShearRun run(scene, initial_shear_state(scene));
  run.advance(scene->steps);
  const KernelSetup setup = scene->kernel_setup();
  return race_variants::from_state(run.state(), setup.box, setup.law, setup.dt,
                                   setup.law.contact_distance + setup.skin);
}

// race_variants::check_variants, one line per variant and thread count.
bool verify(const ContactScene& scene) {
  std::fprintf(stderr, "race variants against the serial reference (%zu particles, %zu contacts):\n", scene.particles(),
               scene.contacts());
  bool ok = true;
  for (const race_variants::Check& c : race_variants::check_variants(scene)) {
    std::fprintf(stderr,
                 "  %-20s %d thread(s): net forces %s (normwise %.2e), pair f %s, %s the other thread count: %s\n",
                 std::string(c.variant).c_str(), c.threads, c.net_forces_bitwise ? "bitwise equal" : "differ",
                 c.net_force_difference, c.pair_forces_bitwise ? "bitwise equal" : "DIFFER",
                 c.same_as_other_thread_count ? "bitwise as on" : "differs from", c.passed ? "ok" : "FAILED");
    ok = ok && c.passed;
  }
  return ok;
}

void run_variant(benchmark::State& state, const ContactScene& scene, const Variant& v, int threads) {
  Workspace w(scene, threads);
  PassResult r;
  r.resize(scene);
  for (auto _ : state) {
    v.run(scene, w, r);
    benchmark::DoNotOptimize(r.fx.data());
    benchmark::ClobberMemory();
  }
  const auto contacts = static_cast<double>(scene.contacts()) * static_cast<double>(state.iterations());
  using benchmark::Counter;
  state.counters["time_per_contact"] = Counter(contacts, Counter::kIsRate | Counter::kInvert);
  state.counters["contacts"] = Counter(static_cast<double>(scene.contacts()));
  state.counters["threads"] = Counter(threads);
}

struct Flags {
  std::size_t particles = 10976;
  double phi = 0.6;
  bool verify_only = false;
};

Flags take_flags(int& argc, char** argv) {
  Flags flags;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--verify-only") {
      flags.verify_only = true;
    } else if (arg.rfind("--particles=", 0) == 0) {
      flags.particles = std::stoul(arg.substr(12));
    } else if (arg.rfind("--phi=", 0) == 0) {
      flags.phi = std::stod(arg.substr(6));
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  return flags;
}

}  // namespace
}  // namespace shearbench

int main(int argc, char** argv) {
  using namespace shearbench;
  // First: libgomp has read its environment already; this may re-execute the program once.
  apply_openmp_defaults(argv, "shearbench_race_bench");
  const Flags flags = take_flags(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  static const ContactScene scene = contact_scene(flags.particles, flags.phi);
  if (!verify(scene)) return 1;
  if (flags.verify_only) return 0;
  benchmark::AddCustomContext("git_revision", shearbench::git_revision());
  benchmark::AddCustomContext("openmp", describe(openmp_environment()));
  benchmark::AddCustomContext(
      "scene", fmt::format("N = {}, phi = {}, {} contacts, sheared 1000 steps (kernel_bench scene)", scene.particles(),
                           flags.phi, scene.contacts()));
  for (int threads = 1; threads <= 2; ++threads) {
    for (const Variant& v : race_variants::kVariants) {
      const std::string name =
          fmt::format("race/{}/N={}/phi={}/threads={}", v.name, flags.particles, flags.phi, threads);
      benchmark::RegisterBenchmark(name.c_str(),
                                   [&v, threads](benchmark::State& state) { run_variant(state, scene, v, threads); })
          ->UseRealTime()
          ->Unit(benchmark::kMicrosecond)
          ->MinTime(0.3);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
