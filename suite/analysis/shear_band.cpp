#include <shearbench/analysis/shear_band.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

namespace shearbench {

BandAnalysis analyse_velocity_profile(std::span<const ProfileBin> bins, double side, double shear_rate) {
  if (!(std::isfinite(shear_rate) && shear_rate != 0.0)) {
    throw std::invalid_argument(fmt::format("shear rate = {}: a band needs a finite, non-zero shear rate", shear_rate));
  }
  if (!(std::isfinite(side) && side > 0.0)) {
    throw std::invalid_argument(fmt::format("box side L = {} must be positive and finite", side));
  }
  struct Point {
    double z, velocity, standard_error;
  };
  std::vector<Point> points;
  const double width = side / static_cast<double>(bins.size());
  for (std::size_t k = 0; k < bins.size(); ++k) {
    if (bins[k].count == 0) continue;
    points.push_back({(static_cast<double>(k) + 0.5) * width, bins[k].velocity, bins[k].standard_error});
  }
  if (points.size() < 4) {
    throw std::invalid_argument(fmt::format(
        "{} of the {} profile bins hold particles; a band analysis needs at least 4", points.size(), bins.size()));
  }
  const double jump = shear_rate * side;  // v(z + L) = v(z) + gamma L

  BandAnalysis a;
  // Affine fit with the slope fixed at gamma: the offset is the mean residual.
  double offset = 0.0;
  for (const Point& p : points) offset += p.velocity - shear_rate * p.z;
  offset /= static_cast<double>(points.size());
  double deviation = 0.0, noise = 0.0;
  for (const Point& p : points) {
    const double r = p.velocity - shear_rate * p.z - offset;
    deviation += r * r;
    noise += p.standard_error * p.standard_error;
  }
  const double count = static_cast<double>(points.size());
  a.nonlinearity = std::sqrt(deviation / count) / std::fabs(jump);
  a.noise = std::sqrt(noise / count) / std::fabs(jump);

  // Velocity increments between consecutive occupied bins, the last one across
  // the sheared boundary to the first bin's image; each is placed at the
  // midpoint of its gap and carries the gap's width.
  struct Increment {
    double dv, gap, centre;
  };
  std::vector<Increment> increments;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Point& lower = points[k];
    const bool wraps = k + 1 == points.size();
    const Point& upper = points[wraps ? 0 : k + 1];
    const double upper_z = upper.z + (wraps ? side : 0.0);
    const double upper_v = upper.velocity + (wraps ? jump : 0.0);
    increments.push_back({(upper_v - lower.velocity) / jump, upper_z - lower.z, 0.5 * (upper_z + lower.z)});
  }
  // Narrowest run of consecutive gaps (periodic) whose increments reach half of
  // the jump (as fractions of the jump, they sum to exactly 1).
  const std::size_t m = increments.size();
  double best_width = side;
  double best_centre = 0.0;
  for (std::size_t start = 0; start < m; ++start) {
    double carried = 0.0, spanned = 0.0, weighted_centre = 0.0;
    for (std::size_t length = 0; length < m; ++length) {
      const Increment& inc = increments[(start + length) % m];
      carried += inc.dv;
      spanned += inc.gap;
      weighted_centre += inc.dv * (inc.centre + (start + length >= m ? side : 0.0));
      if (carried >= 0.5) {
        if (spanned < best_width) {
          best_width = spanned;
          best_centre = std::fmod(weighted_centre / carried, side);
        }
        break;
      }
    }
  }
  a.half_shear_width = best_width / side;
  a.band_centre = best_centre;
  a.banded = a.half_shear_width <= kBandWidthFraction && a.nonlinearity > kResolvedDeviations * a.noise;
  return a;
}

std::optional<std::size_t> band_onset(std::span<const BandAnalysis> series, std::size_t persistence) {
  if (persistence == 0) throw std::invalid_argument("band persistence = 0: it must be at least 1 analysis");
  std::size_t run = 0;
  for (std::size_t k = 0; k < series.size(); ++k) {
    run = series[k].banded ? run + 1 : 0;
    if (run == persistence) return k + 1 - persistence;
  }
  return std::nullopt;
}

}  // namespace shearbench
