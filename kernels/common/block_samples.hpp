#pragma once
// Sampled sums per block of kBlock storage slots, added in block order, so
// that a step's sample is the same sum in the same order for any thread count
// and any split (each block is written by one thread at a time).

#include <cstdint>
#include <vector>

#include <shearbench/physics/sampling.hpp>

namespace shearbench::common {

// Zero sums with `bins` profile bins.
inline void reset_sample(StepSample& s, std::size_t bins) {
  s.contact_virial.setZero();
  s.kinetic.setZero();
  s.profile_velocity_sum.assign(bins, 0.0);
  s.profile_count.assign(bins, 0.0);
  s.contacts = 0;
}

class BlockSamples {
 public:
  static constexpr std::size_t kBlock = 256;  // slots per block

  explicit BlockSamples(std::size_t bins) : bins_(bins) {}

  // Blocks for this many slots (at load).
  void resize(std::size_t slots) { blocks_.resize((slots + kBlock - 1) / kBlock); }
  [[nodiscard]] std::size_t size() const noexcept { return blocks_.size(); }

  void reset() {
    for (StepSample& s : blocks_) reset_sample(s, bins_);
  }
  void reset(std::size_t block) { reset_sample(blocks_[block], bins_); }

  [[nodiscard]] StepSample& block(std::size_t block) noexcept { return blocks_[block]; }
  [[nodiscard]] StepSample& of_slot(std::size_t slot) noexcept { return blocks_[slot / kBlock]; }

  // The step's sample: the blocks' sums in block order, and `contacts`.
  [[nodiscard]] StepSample collect(std::uint64_t contacts) const {
    StepSample result;
    reset_sample(result, bins_);
    for (const StepSample& s : blocks_) {
      result.contact_virial += s.contact_virial;
      result.kinetic += s.kinetic;
      for (std::size_t b = 0; b < bins_; ++b) {
        result.profile_velocity_sum[b] += s.profile_velocity_sum[b];
        result.profile_count[b] += s.profile_count[b];
      }
    }
    result.contacts = contacts;
    return result;
  }

 private:
  std::size_t bins_;
  std::vector<StepSample> blocks_;
};

}  // namespace shearbench::common
