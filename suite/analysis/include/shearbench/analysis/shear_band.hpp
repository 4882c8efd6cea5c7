#pragma once
// Shear bands from the mean velocity profile v_x(z) of a Lees-Edwards box.
//
// Under Lees-Edwards boundaries the velocity rises by exactly gamma L across the
// cell (the image above moves at +gamma L), so the profile's increments over one
// period always sum to gamma L, however the flow arranges them. In homogeneous
// shear they are spread evenly; in a band they concentrate in a thin layer while
// the rest of the box moves as a rigid plug. Definitions and thresholds:
// reference/PHYSICS.md, section 11. Units: lengths in a, velocities in a/T_n.

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace shearbench {

// One z bin of a sampled profile: the mean v_x of the particles whose centres
// fell in it, its standard error, and the number of particle samples (0: empty,
// velocity and standard_error are then NaN and the bin is skipped).
struct ProfileBin {
  double velocity = 0.0;
  double standard_error = 0.0;
  std::size_t count = 0;
};

struct BandAnalysis {
  // Root-mean-square deviation of v_x(z) from the best-fitting affine profile
  // gamma z + c, over gamma L: 0 for homogeneous shear, about 0.29 (1/sqrt 12)
  // when the whole jump gamma L sits in one layer between two halves at rest.
  double nonlinearity = 0.0;
  // The same deviation expected from noise alone (rms of the bins' standard
  // errors over gamma L): the deviation is resolved only well above it.
  double noise = 0.0;
  // The narrowest periodic layer of consecutive bins that carries half of the
  // velocity change gamma L, its width as a fraction of L (0.5 for homogeneous
  // shear, -> 1 / bins for a band one bin thick) and its centre [a].
  double half_shear_width = 0.5;
  double band_centre = 0.0;
  // Banded: half the shear sits in at most `kBandWidthFraction` of the cell and
  // the nonlinearity is resolved (more than kResolvedDeviations x noise).
  bool banded = false;
};

inline constexpr double kBandWidthFraction = 0.25;
inline constexpr double kResolvedDeviations = 4.0;

// `bins` equal z bins over [0, side), bin k centred at (k + 1/2) side / bins.
// Needs at least 4 bins with particles and shear_rate != 0; throws
// std::invalid_argument naming the value otherwise.
[[nodiscard]] BandAnalysis analyse_velocity_profile(std::span<const ProfileBin> bins, double side, double shear_rate);

// The first of a series of analyses (in time order) from which `persistence`
// consecutive ones are banded: the band's onset, or nothing.
[[nodiscard]] std::optional<std::size_t> band_onset(std::span<const BandAnalysis> series, std::size_t persistence = 3);

}  // namespace shearbench
