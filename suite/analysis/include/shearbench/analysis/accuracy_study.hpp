#pragma once
// The speed-versus-accuracy study of the binary collision: the
// relative errors of restitution e and contact time T_c against the analytic
// values, for every contact scheme and precision, over T_n/T_r, dt and the
// phase of first touch within a step (random phases: mean and worst case).
// Units: time in T_n; errors relative, |simulated / analytic - 1|.

#include <cstdint>
#include <string>
#include <vector>

#include <shearbench/physics/contact_scheme.hpp>

namespace shearbench {

struct AccuracyGrid {
  std::vector<double> ratios{0.0, 0.1, 0.2, 0.3, 0.4, 0.45, 0.5, 0.54};          // T_n/T_r
  std::vector<double> steps{0.1, 0.05, 0.04, 0.025, 0.02, 0.01, 0.005, 0.0025};  // dt [T_n]
  int phases = 32;                                                               // random touch phases per point
  std::uint64_t seed = 2026;
};

struct AccuracyPoint {
  std::string scheme;
  std::string precision;  // "double" or "float"
  std::string kernel;     // the kernel that ran it
  double ratio = 0.0;
  double dt = 0.0;
  double restitution_error_mean = 0.0;
  double restitution_error_worst = 0.0;
  double contact_time_error_mean = 0.0;
  double contact_time_error_worst = 0.0;
};

// One point: `phases` collisions at phases drawn from seed (the same phases for
// every scheme and precision, so that they are compared on equal terms).
// Throws std::invalid_argument when the pair sticks, or for the reasons of
// simulate_collision.
[[nodiscard]] AccuracyPoint measure_accuracy(const std::string& kernel, const std::string& precision,
                                             const ContactScheme& scheme, double ratio, double dt, int phases,
                                             std::uint64_t seed);

// Every scheme at both precisions (double on `double_kernel`, float on
// `float_kernel`) over the grid.
[[nodiscard]] std::vector<AccuracyPoint> run_accuracy_study(const AccuracyGrid& grid, const std::string& double_kernel,
                                                            const std::string& float_kernel);

}  // namespace shearbench
