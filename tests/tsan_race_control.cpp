// The negative and positive controls of the ThreadSanitizer run (scripts/tsan.sh):
// one contact pass of a small sheared box, its pair forces summed into the net
// forces on 2 threads.
//
//   tsan_race_control racy   the lost update: both particles of every pair
//                            updated with a plain +=, so two threads that share
//                            a particle race on it. ThreadSanitizer must report
//                            a data race in lost_update_race.
//   tsan_race_control clean  every race-avoidance variant of the benchmarks
//                            (suite/bench/race_variants: owner ranges with
//                            deferred forces, atomics, per-thread buffers, no
//                            third law), each synchronised by OpenMP barriers
//                            and atomics only: no report, which needs Archer
//                            to tell ThreadSanitizer what those do.
//
// Built only with SHEARBENCH_TSAN: without ThreadSanitizer, `racy` is a program
// with undefined behaviour and nothing to check it. tests/tsan_expect.cmake runs
// it and checks what ThreadSanitizer and Archer printed.
// Units: a = 1, m = 1, K = 1 (T_n = 1).

#include <omp.h>

#include <cstdint>
#include <cstdio>
#include <string_view>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/race_variants/pair_accumulation.hpp>

namespace {

using namespace shearbench;

// The `atomics` variant's walk without its atomics.
void lost_update_race(const race_variants::ContactScene& scene, race_variants::Workspace& w,
                      race_variants::PassResult& out) {
  const race_variants::PairForce pair(scene);
  double* fx = out.fx.data();
  double* fy = out.fy.data();
  double* fz = out.fz.data();
#pragma omp parallel num_threads(w.threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t first = w.half_bounds[t], last = w.half_bounds[t + 1];
    for (std::size_t i = last; i-- > first;) {
      for (std::uint32_t e = scene.row_start[i + 1]; e-- > scene.row_start[i];) {
        const std::uint32_t j = scene.partner[e];
        const Vec3 p = pair(static_cast<std::uint32_t>(i), j, scene.history[e], out.force[e]);
        fx[i] -= p.x();
        fy[i] -= p.y();
        fz[i] -= p.z();
        fx[j] += p.x();
        fy[j] += p.y();
        fz[j] += p.z();
      }
    }
  }
}

// A 500-particle sheared box after 10 steps of the oracle, with a coated
// contact distance so that it has contacts, as a contact list.
race_variants::ContactScene small_scene() {
  ShearScene scene;
  scene.particles = 500;
  scene.volume_fraction = 0.6;
  scene.law = {1.0, 1.0 / 0.3, 2.0};
  scene.shear_rate = 0.05;
  scene.dt = 0.02;
  scene.packing_sweeps = 20;
  scene.seed = 3;
  KernelSetup setup = scene.kernel_setup();
  setup.law.contact_distance = 2.06;
  SystemState state = initial_shear_state(validate(scene));
  auto oracle = make_kernel("oracle", setup);
  oracle->load(state);
  for (int s = 0; s < 10; ++s) oracle->step(false);
  oracle->save(state);
  return race_variants::from_state(state, setup.box, setup.law, setup.dt, setup.law.contact_distance + setup.skin);
}

// Pairs whose partner lies in the other thread's row range: the particles the
// two threads share.
std::size_t shared_pairs(const race_variants::ContactScene& scene, const race_variants::Workspace& w) {
  std::size_t crossing = 0;
  for (std::size_t i = 0; i < w.half_bounds[1]; ++i) {
    for (std::uint32_t e = scene.row_start[i]; e < scene.row_start[i + 1]; ++e)
      crossing += scene.partner[e] >= w.half_bounds[1];
  }
  return crossing;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string_view mode = argc == 2 ? argv[1] : "";
  if (mode != "racy" && mode != "clean") {
    std::fprintf(stderr, "usage: tsan_race_control racy|clean\n");
    return 2;
  }
  const race_variants::ContactScene scene = small_scene();
  race_variants::Workspace w(scene, 2);
  const std::size_t crossing = shared_pairs(scene, w);
  if (crossing == 0) {
    std::fprintf(stderr, "tsan_race_control: the two threads share no particle: nothing to race on\n");
    return 1;
  }
  race_variants::PassResult out;
  out.resize(scene);
  if (mode == "racy") {
    lost_update_race(scene, w, out);
  } else {
    for (const race_variants::Variant& v : race_variants::kVariants) v.run(scene, w, out);
  }
  std::printf("tsan_race_control %s: %zu pairs, %zu shared by the 2 threads\n", argv[1], scene.contacts(), crossing);
  return 0;
}
