#pragma once
// The oracle: a plain serial array-of-structs kernel with Eigen vectors, written
// to be obviously correct rather than fast. Every other kernel is checked
// against it.
//
// Neighbours come from an all-pairs search within r0 + skin, kept in (i, j)
// order, rebuilt whenever the list may be stale (list_staleness.hpp). Contacts
// are evaluated in that order whatever the list's age, so the result does not
// depend on when the list was rebuilt. Force history lives in an ordered map
// keyed by particle ids, separate from the list, so a rebuild cannot lose it.

#include <cstdint>
#include <map>
#include <string_view>
#include <utility>
#include <vector>

#include <shearbench/kernels/kernel.hpp>

namespace shearbench {

class OracleKernel {
 public:
  static constexpr std::string_view name = "oracle";
  static constexpr std::string_view description =
      "serial AoS reference: all-pairs neighbour search, ordered-map force history";
  static constexpr int max_threads = 1;
  static constexpr unsigned contact_events = kAllContactEvents;

  explicit OracleKernel(const KernelSetup& setup);

  void load(const SystemState& state);
  void save(SystemState& state) const;
  StepSample step(bool sample);
  void evaluate_forces();
  [[nodiscard]] KernelCounters counters() const { return counters_; }
  [[nodiscard]] KernelPhaseTimes phase_times() const { return phase_times_; }

 private:
  using PairKey = std::pair<std::uint32_t, std::uint32_t>;

  void evaluate_contacts(double offset, StepSample* sample);
  template <class Features>  // a StepFeatures (step_features.hpp)
  void evaluate_contacts(double offset, StepSample* sample);
  void rebuild_neighbours(double offset);
  [[nodiscard]] bool neighbours_may_be_stale() const;

  KernelSetup setup_;
  pair::StepLaw<double> law_;  // r0 and the contact laws' coefficients for dt (pair::contact_step)
  std::uint64_t step_ = 0;
  std::vector<Vec3> position_;
  std::vector<Vec3> velocity_;  // at step - 1/2
  std::vector<Vec3> force_;     // net contact force at step

  std::vector<PairKey> neighbours_;
  std::uint64_t build_step_ = 0;
  std::vector<Vec3> nonaffine_displacement_;  // since the last build
  std::vector<double> build_height_;          // z at the build, moved with z-wraps

  std::map<PairKey, double> history_;  // f of every pair in contact
  KernelCounters counters_;
  KernelPhaseTimes phase_times_;  // of the steps, when setup_.time_phases
};

static_assert(ContactKernel<OracleKernel>);

}  // namespace shearbench
