#pragma once
// A head-on binary collision run through a kernel, with the contact time and
// restitution measured from the trajectory (the simulated points of the
// paper's Figs. 1 and 2). Units: a = m = K = 1, so T_n = 1 and R = 1 / ratio.

#include <cstdint>
#include <optional>
#include <string>

#include <shearbench/physics/contact_law.hpp>

namespace shearbench {

struct CollisionSetup {
  ContactModel model = ContactModel::series;
  double ratio = 0.3;  // T_n / T_r, >= 0 (0: no dashpot relaxation for series)
  double dt = 0.02;    // [T_n]
  double phase = 0.0;  // where in a step the first touch falls, in [0, 1)
  std::string kernel = "oracle";
  double skin = 0.3;
  double max_time = 60.0;               // [T_n]; a pair still in contact then is reported as stuck
  ContactScheme scheme = kPlainScheme;  // integration of the series law (contact_scheme.hpp)
  bool allow_unstable_scheme = false;   // run explicit Euler beyond dt = 2 T_r anyway
};

struct CollisionMeasurement {
  std::optional<double> contact_time;  // T_c / T_n, empty when the pair stuck
  double restitution = 0.0;            // rebound over approach speed; 0 when stuck
  double approach_speed = 0.0;         // relative speed used [a / T_n]
  std::uint64_t steps = 0;             // steps run
  std::uint64_t rebuilds = 0;          // neighbour-list rebuilds during the run
};

// Throws std::invalid_argument for out-of-range parameters or an unknown kernel.
[[nodiscard]] CollisionMeasurement simulate_collision(const CollisionSetup& setup);

}  // namespace shearbench
