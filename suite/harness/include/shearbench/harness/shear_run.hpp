#pragma once
// The shear-box harness: packing, initial state, the step schedule, stress
// sampling and averages, for any kernel (reference/PHYSICS.md sections 6 and 7).
//
// Stress convention: sigma is tension positive (the paper's eqs. 13 and 22),
// sigma = -(P_c + P_s) with P the momentum flux (compression positive). In steady
// shear the normal components are negative and sigma_xz > 0 for w = gamma z e_x.
// Units: stress m / (a T_n^2); time T_n.

#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <shearbench/kernels/kernel.hpp>
#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {

struct StressSample {
  std::uint64_t step = 0;
  double time = 0.0;                   // [T_n]
  double strain = 0.0;                 // gamma t
  Mat3 collisional = Mat3::Zero();     // -P_c
  Mat3 streaming = Mat3::Zero();       // -P_s
  double contacts_per_particle = 0.0;  // 2 * contacts / N
};

// A stretch of a run's steps done by one kernel on one thread count (a run
// resumed on another kernel has several).
struct RunSegment {
  std::string kernel;
  int threads = 1;
  std::uint64_t first_step = 0;  // the stretch took steps first_step + 1 .. last_step
  std::uint64_t last_step = 0;
};

struct ShearResult {
  double side = 0.0;
  double packing_acceptance = 0.0;
  double initial_overlap = 0.0;       // the packing's largest overlap (NaN when resumed: unknown)
  std::vector<StressSample> samples;  // every sample, warm-up included
  // Averages over the samples after the warm-up; NaN when there are none
  // (averaged_samples == 0: sampling off), never a made-up zero.
  Mat3 mean_collisional = Mat3::Constant(NAN);
  Mat3 mean_streaming = Mat3::Constant(NAN);
  double mean_contacts_per_particle = NAN;
  // Per z bin (bin centres at (k + 1/2) L / bins), over the averaged samples:
  // the mean v_x of the particles in the bin (NaN for a bin never occupied),
  // the particle count summed over the samples, and the standard error of the
  // mean from the spread of the per-sample bin means, treating the samples as
  // independent (NaN with fewer than two; an underestimate when samples are
  // closer than the flow's correlation time).
  std::vector<double> velocity_profile;
  std::vector<double> profile_count;
  std::vector<double> profile_standard_error;
  std::size_t averaged_samples = 0;
  std::vector<RunSegment> segments;
  KernelCounters counters;
  // Stepping time only, not packing, summed over every invocation of a run
  // that was checkpointed and resumed (and so over every kernel of its segments).
  double wall_seconds = 0.0;
  double particle_steps_per_second = 0.0;  // N * steps / wall_seconds
  // The same for this ShearRun object alone (this invocation: the steps since
  // it was started or resumed), which a resumed benchmark must be read by.
  std::uint64_t invocation_steps = 0;
  // Of those, the steps that a multi-thread kernel's adaptive team ran as its
  // threads' work in turn on one thread (KernelCounters::serial_steps), where
  // it measured that faster: a loaded machine, or a box too small to share.
  std::uint64_t invocation_serial_steps = 0;
  double invocation_wall_seconds = 0.0;
  double invocation_particle_steps_per_second =
      NAN;  // N * invocation_steps / invocation_wall_seconds; NaN without steps
  // Where this invocation's kernel steps spent their time (Kernel::phase_times:
  // per phase the mean over threads, seconds); a ShearRun times its kernel's
  // phases always.
  KernelPhaseTimes invocation_phase_seconds;

  [[nodiscard]] Mat3 mean_total() const { return mean_collisional + mean_streaming; }
  [[nodiscard]] bool has_averages() const { return averaged_samples > 0; }
};

// The harness takes only a CheckedShearScene (validate() in shear_scene.hpp), so
// its values are checked once, before any of it runs, and never again here.

// Packed positions, affine velocities w = gamma z e_x, no contacts, step 0.
// Throws std::invalid_argument when the scene cannot be packed.
// `progress`: the packing's progress on standard error when it is a terminal.
// `largest_overlap`: the packing's (Packing::largest_overlap; 0 for fcc).
// `stop`: PackingRequest::stop (the packing throws PackingInterrupted when set).
[[nodiscard]] SystemState initial_shear_state(const CheckedShearScene& scene, double* packing_acceptance = nullptr,
                                              bool progress = false, double* largest_overlap = nullptr,
                                              const std::atomic<bool>* stop = nullptr);

// A run that went unstable: a non-finite position, velocity or contact force, a
// particle outside the box, or a particle lost. what() names the step, the time,
// the particle (or pair) and the value. Thrown by ShearRun, which then refuses
// to checkpoint, so the last checkpoint written stays the last good state.
class UnstableRunError : public std::runtime_error {
 public:
  UnstableRunError(const std::string& what, std::uint64_t step) : std::runtime_error(what), step_(step) {}
  [[nodiscard]] std::uint64_t step() const noexcept { return step_; }  // the step found bad

 private:
  std::uint64_t step_;
};

// Positions may lie this far (relative to L) outside [0, L) before a particle
// counts as having left the box: kernels wrap into [0, L) after every drift.
inline constexpr double kWrapTolerance = 1e-9;

// The first fault of a state that should hold `particles` particles in a box of
// side L, as a sentence naming the particle (or pair) and the value; empty when
// there is none (count right, positions finite and inside, velocities and
// contact forces finite).
[[nodiscard]] std::string find_state_fault(const SystemState& state, std::size_t particles, double side);

// The largest speed relative to the mean flow w = gamma z e_x that a particle
// of a healthy run can have, from the scene [a / T_n]. Derivation: two spheres
// closing head-on at speed v, reduced mass mu = m/2, feel while approaching at
// most the force K delta (+ R v in the parallel model; the series force during
// a monotone approach is K times an exponentially weighted part of the
// approach, so at most K delta, and never a dashpot term). The speed lost while
// the overlap delta grows from 0 to r0, staying above some v_end > 0, is then
// at most the integral of (K delta / (mu v_end) + R / mu) d delta
// = K r0^2 / (2 mu v_end) + R r0 / mu. With v_end = r0 sqrt(K / (2 mu)), which
// makes v_end + K r0^2 / (2 mu v_end) smallest (= sqrt(2) r0 omega,
// omega = sqrt(K/mu) = sqrt(2)/T_n), any closing speed above
//   2 r0 / T_n (+ 2 R r0 / m in the parallel model)
// brings the two centres together with speed to spare: the overlap exceeds the
// whole contact distance, which no resolved contact does. A particle moving
// that fast relative to the mean flow, plus the largest mean-flow difference
// between neighbours gamma r0, meets its next neighbour that way. The bound
// is a sufficient condition for an unresolved contact, so a run below it can
// be physically anything, but a run above it is not a small-overlap contact
// model any more: it has blown up (a time step too large for the contacts it
// meets, or a shear far outside the model's regime). Measured on the extremes
// the suite accepts (tests/stability_test.cpp, Extremes: phi up to 0.74048,
// gamma T_r = 0.9, i.e. gamma T_n = 0.27): the fastest particle reaches 1.0
// a/T_n against a limit of 4.5 a/T_n; the blow-ups it stops reach it within
// tens of steps on their way to speeds of 1e10 and more.
[[nodiscard]] double fluctuation_speed_limit(const ShearScene& scene);

// The first particle whose speed relative to the mean flow exceeds `limit`,
// as a sentence naming the particle, its speed and the limit; empty when none.
[[nodiscard]] std::string find_runaway_particle(const SystemState& state, double shear_rate, double limit);

// Shear rates outside the model's regime that are still run, each as a sentence
// with the numbers and the reason: gamma T_n above 0.1 (contacts last a large
// fraction of the shear time, so the binary-collision picture behind the model
// fails), and, for the series model, gamma T_r of 1 or more (the dashpot
// relaxes a contact's force more slowly than the shear renews the contacts, so
// the dissipation cannot keep up with the shear heating: with T_r infinite,
// none at all). validate() refuses |gamma| T_n above kLargestShearRate.
[[nodiscard]] std::vector<std::string> shear_regime_warnings(const ShearScene& scene);

// Called after each step with the number of steps done.
using StepObserver = std::function<void(std::uint64_t)>;

// A shear run that can stop at any step, write a checkpoint and be resumed
// from it with bitwise the same continuation for deterministic kernels.
class ShearRun {
 public:
  // A fresh run from the given state (normally initial_shear_state's).
  ShearRun(const CheckedShearScene& scene, const SystemState& initial);
  ShearRun(ShearRun&&) noexcept;
  ShearRun& operator=(ShearRun&&) noexcept;
  ~ShearRun();

  // Resumes a run from a checkpoint written by write_checkpoint. The scene may
  // differ from the checkpointed one only in steps, kernel and threads; anything
  // else is refused with std::invalid_argument naming the differing scenes.
  [[nodiscard]] static ShearRun resume(const CheckedShearScene& scene, const std::filesystem::path& checkpoint);

  // Steps until `last_step` (at most scene.steps) or until *stop becomes true,
  // checked between steps. Throws UnstableRunError when a stress sample is not
  // finite (checked at every sample) or the state is faulty (find_state_fault,
  // checked every 100 steps and at the last step); the run cannot be continued
  // or checkpointed after that.
  void advance(std::uint64_t last_step, const StepObserver& observer = {}, const std::atomic<bool>* stop = nullptr);

  [[nodiscard]] std::uint64_t step() const noexcept;
  [[nodiscard]] bool finished() const noexcept;
  // The particles and contacts now (a save() of the kernel).
  [[nodiscard]] SystemState state() const;
  // Atomic (temporary file, then rename): state, samples and averages so far.
  // Throws UnstableRunError, writing nothing, when the state is faulty.
  void write_checkpoint(const std::filesystem::path& path) const;
  // Averages over the samples after the warm-up taken so far.
  [[nodiscard]] ShearResult result() const;

 private:
  struct Impl;
  explicit ShearRun(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Runs the scene from the given state (normally initial_shear_state's).
[[nodiscard]] ShearResult run_shear(const CheckedShearScene& scene, const SystemState& initial,
                                    const StepObserver& observer = {});

// Packs and runs the scene. Throws std::invalid_argument when it cannot be
// packed, before any step is taken.
[[nodiscard]] ShearResult run_shear(const CheckedShearScene& scene, const StepObserver& observer = {});

}  // namespace shearbench
