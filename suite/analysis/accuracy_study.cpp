#include <shearbench/analysis/accuracy_study.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/harness/collision.hpp>

namespace shearbench {

AccuracyPoint measure_accuracy(const std::string& kernel, const std::string& precision, const ContactScheme& scheme,
                               double ratio, double dt, int phases, std::uint64_t seed) {
  if (phases < 1) throw std::invalid_argument(fmt::format("phases = {} is out of range: it must be >= 1", phases));
  const reference::CollisionOutcome exact = reference::series_collision(ratio);
  if (exact.sticks()) {
    throw std::invalid_argument(
        fmt::format("ratio T_n/T_r = {} is out of range for the accuracy study: the pair "
                    "sticks above {}",
                    ratio, reference::series_critical_ratio()));
  }
  AccuracyPoint point{std::string(to_string(scheme)), precision, kernel, ratio, dt};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 1.0);
  for (int k = 0; k < phases; ++k) {
    CollisionSetup setup;
    setup.ratio = ratio;
    setup.dt = dt;
    setup.phase = phase(rng);
    setup.kernel = kernel;
    setup.scheme = scheme;
    const CollisionMeasurement run = simulate_collision(setup);
    // A simulated pair that sticks where the analytic one rebounds: error 1.
    const double e_error = std::fabs(run.restitution / exact.restitution - 1.0);
    const double t_error = run.contact_time ? std::fabs(*run.contact_time / *exact.contact_time - 1.0) : 1.0;
    point.restitution_error_mean += e_error / phases;
    point.contact_time_error_mean += t_error / phases;
    point.restitution_error_worst = std::max(point.restitution_error_worst, e_error);
    point.contact_time_error_worst = std::max(point.contact_time_error_worst, t_error);
  }
  return point;
}

std::vector<AccuracyPoint> run_accuracy_study(const AccuracyGrid& grid, const std::string& double_kernel,
                                              const std::string& float_kernel) {
  std::vector<AccuracyPoint> points;
  for (const NamedScheme& named : kContactSchemes) {
    for (const auto& [precision, kernel] : {std::pair{"double", double_kernel}, std::pair{"float", float_kernel}}) {
      for (const double ratio : grid.ratios) {
        for (const double dt : grid.steps) {
          points.push_back(measure_accuracy(kernel, precision, named.scheme, ratio, dt, grid.phases, grid.seed));
        }
      }
    }
  }
  return points;
}

}  // namespace shearbench
