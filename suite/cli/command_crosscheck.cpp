// `shearbench crosscheck`: every kernel against the oracle on one scene.
//
// The scene is packed, then sheared by the oracle until contacts with history
// exist; from that state every kernel on every thread count takes `--steps`
// steps, and the table gives the largest relative differences from the oracle
// (positions relative to the box side, velocities and contact forces relative
// to their largest magnitude) and the number of contacts present in one and
// not the other. Exits with status 1 if any kernel exceeds its tolerance.

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include <fmt/format.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/io/validate.hpp>
#include <shearbench/harness/collision.hpp>
#include <shearbench/harness/shear_run.hpp>

#include "commands.hpp"
#include "scene_options.hpp"

namespace shearbench::cli {
namespace {

struct Difference {
  double position = 0.0;
  double velocity = 0.0;
  double force = 0.0;
  std::size_t unmatched_contacts = 0;
  [[nodiscard]] double largest() const { return std::max({position, velocity, force}); }
};

Difference compare(const SystemState& reference, const SystemState& other, double side) {
  Difference d;
  double v_scale = 0.0, f_scale = 0.0;
  for (const Vec3& v : reference.velocity) v_scale = std::max(v_scale, v.norm());
  for (const ContactRecord& c : reference.contacts) f_scale = std::max(f_scale, std::fabs(c.force));
  for (std::size_t i = 0; i < reference.size(); ++i) {
    Vec3 dx = other.position[i] - reference.position[i];
    for (int k = 0; k < 3; ++k) dx[k] -= std::nearbyint(dx[k] / side) * side;  // a wrap on one side only
    d.position = std::max(d.position, dx.norm() / side);
    d.velocity = std::max(d.velocity, (other.velocity[i] - reference.velocity[i]).norm() / v_scale);
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> forces;
  for (const ContactRecord& c : reference.contacts) forces[{c.i, c.j}] = c.force;
  for (const ContactRecord& c : other.contacts) {
    const auto found = forces.find({c.i, c.j});
    if (found == forces.end()) {
      ++d.unmatched_contacts;
      continue;
    }
    d.force = std::max(d.force, std::fabs(c.force - found->second) / f_scale);
    forces.erase(found);
  }
  d.unmatched_contacts += forces.size();
  return d;
}

}  // namespace

void add_crosscheck_command(CLI::App& app) {
  struct Options {
    ShearSceneOptions box;
    std::uint64_t prepare_steps = 300;
  };
  auto options = std::make_shared<Options>();
  ShearScene& scene = options->box.scene;
  scene.particles = 1000;
  scene.volume_fraction = 0.5;
  scene.shear_rate = 0.05;
  scene.steps = 2;  // the second step's kick carries the first step's new forces into the velocities
  scene.packing_sweeps = 100;
  auto* command = app.add_subcommand("crosscheck",
                                     "Run every kernel on one scene and print its differences from "
                                     "the oracle; exit status 1 if any exceeds its tolerance");
  add_shear_scene_options(*command, options->box,
                          kBoxOptions | kModelOption | kShearRateOption | kTimeStepOption | kPackingOptions);
  command->add_option("--steps", scene.steps, "Steps compared (the tolerance grows in proportion)")
      ->transform(integer_in("steps", 1))
      ->capture_default_str();
  command->add_option("--prepare", options->prepare_steps, "Oracle steps that build contacts first")
      ->transform(integer_in("preparation steps", 0))
      ->capture_default_str();
  command->callback([options] {
    ShearScene s = options->box.with_law();
    s.kernel = "oracle";
    s.threads = 1;
    s.sample_every = 0;
    s.steps = options->prepare_steps + 1;
    const CheckedShearScene checked = validate(s);
    ShearRun preparation(checked, initial_shear_state(checked));
    preparation.advance(options->prepare_steps);
    const SystemState start = preparation.state();
    const KernelSetup setup = s.kernel_setup();
    auto run = [&](const std::string& kernel, int threads) {
      KernelSetup k = setup;
      k.threads = threads;
      auto instance = make_kernel(kernel, k);
      instance->load(start);
      for (std::uint64_t step = 0; step < options->box.scene.steps; ++step) instance->step(false);
      SystemState out;
      instance->save(out);
      return out;
    };
    const SystemState reference = run("oracle", 1);
    fmt::print(
        "crosscheck: N = {}, phi = {}, {} model, T_n/T_r = {}, gamma T_n = {}, dt = {}; {} contacts after {} "
        "oracle steps, {} step(s) compared\n",
        s.particles, s.volume_fraction, to_string(s.model), options->box.ratio, s.shear_rate, s.dt,
        start.contacts.size(), options->prepare_steps, options->box.scene.steps);
    fmt::print("{:<16} {:>7} {:>11} {:>11} {:>11} {:>9} {:>10}  {}\n", "kernel", "threads", "position", "velocity",
               "force", "unmatched", "tolerance", "verdict");
    bool all_pass = true;
    for (const KernelInfo& info : registered_kernels()) {
      if (info.name == "oracle") continue;
      for (int threads = 1; threads <= std::min(info.max_threads, 2); ++threads) {
        const Difference d = compare(reference, run(std::string(info.name), threads), setup.box.side);
        // The tolerance is for one step; allow it to grow with the steps compared.
        const double tolerance = info.crosscheck_tolerance * static_cast<double>(options->box.scene.steps);
        const bool pass = d.largest() <= tolerance && d.unmatched_contacts == 0;
        all_pass = all_pass && pass;
        fmt::print("{:<16} {:>7} {:>11.3e} {:>11.3e} {:>11.3e} {:>9} {:>10.1e}  {}\n", info.name, threads, d.position,
                   d.velocity, d.force, d.unmatched_contacts, tolerance, pass ? "ok" : "EXCEEDS");
      }
    }
    if (!all_pass) throw std::runtime_error("a kernel differs from the oracle by more than its tolerance");
  });
}

}  // namespace shearbench::cli
