#include <shearbench/analysis/order_parameter.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>

namespace shearbench {

double bond_orientational_order(const std::vector<Vec3>& positions, const LeesEdwardsBox& box, double offset,
                                double cutoff, std::size_t centres) {
  constexpr int l = 6;
  const std::size_t n = positions.size();
  if (n < 2 || centres == 0) return 0.0;
  const std::size_t stride = n > centres ? n / centres : 1;
  const double cutoff_squared = cutoff * cutoff;
  std::array<std::complex<double>, 2 * l + 1> sum{};
  std::size_t bonds = 0;
  for (std::size_t i = 0; i < n; i += stride) {
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const Vec3 d = minimum_image(box, offset, positions[j] - positions[i]).vector;
      const double r_squared = d.squaredNorm();
      if (r_squared >= cutoff_squared || r_squared == 0.0) continue;
      const double polar = std::acos(std::clamp(d.z() / std::sqrt(r_squared), -1.0, 1.0));
      const double azimuth = std::atan2(d.y(), d.x());
      for (int m = 0; m <= l; ++m) {
        // std::sph_legendre is Y_lm(theta, 0) for m >= 0; Y_l,-m = (-1)^m conj(Y_lm).
        const std::complex<double> y =
            std::sph_legendre(l, static_cast<unsigned>(m), polar) * std::polar(1.0, static_cast<double>(m) * azimuth);
        sum[static_cast<std::size_t>(l + m)] += y;
        if (m > 0) sum[static_cast<std::size_t>(l - m)] += (m % 2 ? -1.0 : 1.0) * std::conj(y);
      }
      ++bonds;
    }
  }
  if (bonds == 0) return 0.0;
  double total = 0.0;
  for (const auto& s : sum) total += std::norm(s / static_cast<double>(bonds));
  return std::sqrt(4.0 * std::numbers::pi / (2 * l + 1) * total);
}

double fcc_translational_order(const std::vector<Vec3>& positions, double side, int cells) {
  if (positions.empty() || cells <= 0) return 0.0;
  const double k = 2.0 * std::numbers::pi * static_cast<double>(cells) / side;
  std::complex<double> sum = 0.0;
  for (const Vec3& x : positions) sum += std::polar(1.0, k * (x.x() + x.y() + x.z()));
  return std::abs(sum) / static_cast<double>(positions.size());
}

int fcc_cells_for(std::size_t particles) {
  // The packing's own rule (packing.cpp).
  int cells = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(particles) / 4.0) - 1e-9));
  while (4 * static_cast<std::size_t>(cells) * static_cast<std::size_t>(cells) * static_cast<std::size_t>(cells) <
         particles) {
    ++cells;
  }
  return cells;
}

}  // namespace shearbench
