#pragma once
// A sheared periodic box (reference/PHYSICS.md section 6): every parameter of one run.
// Units: see physics/units.hpp; values are dimensional (the command line fixes
// a = m = K = 1).

#include <cstdint>
#include <limits>
#include <numbers>
#include <string>

#include <shearbench/kernels/kernel.hpp>
#include <shearbench/harness/initial_state.hpp>

namespace shearbench {

struct ShearScene {
  std::size_t particles = 108;   // N
  double volume_fraction = 0.5;  // phi = N (4/3) pi a^3 / L^3
  double radius = 1.0;           // a
  double mass = 1.0;             // m
  ContactModel model = ContactModel::series;
  ContactLaw law = ContactLaw::from_ratio(1.0, 0.3, 1.0, 2.0);  // K, R (T_n/T_r = 0.3 at m = 1), r0
  ContactScheme scheme = kPlainScheme;                          // integration of the series law (contact_scheme.hpp)
  double shear_rate = 1e-2;                                     // gamma [1/T_n]
  double dt = 0.02;                                             // [T_n]
  std::uint64_t steps = 10000;
  std::uint64_t warmup_steps = 0;   // steps before averages start
  std::uint64_t sample_every = 10;  // steps between stress samples; 0: no sampling
  std::size_t profile_bins = 10;    // z bins of the mean-velocity profile; 0: none
  std::uint64_t seed = 1;
  int packing_sweeps = 1000;                 // random trial moves per particle in the fcc packing
  InitialState initial = InitialState::fcc;  // the packing the run starts from (packing.hpp)
  std::string kernel = "oracle";
  int threads = 1;
  double skin = 0.3;  // neighbour-list skin, a length (scene files give run.skin in radii)
  // validate() refuses dt at or above the leapfrog stability limit
  // (shearbench/harness/stability.hpp); false runs it anyway (tests of the blow-up). Not part
  // of the trajectory, so not of the checkpoint's scene fingerprint.
  bool stability_check = true;

  // T_n = sqrt(m/K) and T_r = R/K.
  [[nodiscard]] double spring_time() const;
  [[nodiscard]] double relaxation_time() const { return law.relaxation_time(); }
  // The effective viscosity C2 = 2 a sigma_xz / (R gamma) (reference/PHYSICS.md
  // section 7) per unit of sigma_xz: 2 a / (R gamma); NaN where C2 is not
  // defined (no shear, or no dashpot: R infinite). Every C2 the suite writes is
  // this times a sigma_xz.
  [[nodiscard]] double effective_viscosity_factor() const;
  // L from N and phi.
  [[nodiscard]] double box_side() const;
  [[nodiscard]] KernelSetup kernel_setup() const;
};

// The fcc close packing pi/sqrt(18) = 0.7404805: no packing of equal spheres
// is denser, so validate() accepts phi in (0, kLargestVolumeFraction].
inline constexpr double kLargestVolumeFraction = std::numbers::pi / (3.0 * std::numbers::sqrt2);

// The largest |gamma| T_n validate() accepts. Neighbours a contact distance r0
// apart in z close at the mean-flow speed gamma r0; a head-on contact closing
// faster than 2 r0/T_n overlaps by the whole contact distance
// (fluctuation_speed_limit in shear_run.hpp), so above gamma T_n = 2 the mean
// flow alone drives spheres through one another and no contact is resolved.
inline constexpr double kLargestShearRate = 2.0;

// The kernels index particles with 32-bit integers (contact records, cells,
// neighbour lists); validate() refuses N above this.
inline constexpr std::size_t kMaxParticles = std::numeric_limits<std::uint32_t>::max() / 2;

class CheckedShearScene;

// Throws std::invalid_argument naming the first bad value and its allowed range,
// including an unknown kernel, a thread count the kernel cannot use and a box too
// small for the minimum-image convention, and (unless scene.stability_check is
// false) a time step at or above the stability limit, and a sample interval
// that puts no sample after the warm-up (sample_every = 0, sampling off, is
// allowed: the averages are then NaN, reported as null). Packability is checked by
// the packing. Every check of a shear scene's values is here, once: the command
// line and the scene files build a ShearScene and call this; the harness takes
// only its result.
CheckedShearScene validate(const ShearScene& scene);

// A ShearScene that validate() accepted. Only validate() makes one (and
// serial(), which keeps it valid), so a harness entry point that takes it
// (shear_run.hpp, lammps_export.hpp, rheology_point.hpp) knows its values are
// in range without checking them again; read-only, so that it stays so.
class CheckedShearScene {
 public:
  [[nodiscard]] const ShearScene& get() const noexcept { return scene_; }
  [[nodiscard]] const ShearScene& operator*() const noexcept { return scene_; }
  [[nodiscard]] const ShearScene* operator->() const noexcept { return &scene_; }
  // For the functions that only read a scene (stability_limit, box_side, ...).
  operator const ShearScene&() const noexcept { return scene_; }  // NOLINT(google-explicit-constructor)

  // The same scene on one thread: every kernel runs on one thread, and the
  // memory a run needs does not grow with fewer threads, so it stays valid.
  [[nodiscard]] CheckedShearScene serial() const {
    CheckedShearScene copy = *this;
    copy.scene_.threads = 1;
    return copy;
  }

 private:
  explicit CheckedShearScene(const ShearScene& scene) : scene_(scene) {}
  friend CheckedShearScene validate(const ShearScene& scene);
  ShearScene scene_;
};

}  // namespace shearbench
