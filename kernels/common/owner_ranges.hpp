#pragma once
// Owner ranges and deferred cross-range forces: the race-avoidance scheme of
// the list kernels (kernels/README.md), for any thread count.
//
// Thread t owns the storage indices [begin(t), end(t)): whole blocks of kBlock
// particles, so that every sampling block has one owner and the sweeps of a
// pair loop (divisors of kBlock) are the same for every split. A thread writes
// the net force of its own particles only; a pair whose partner lies in a
// higher thread's range is deferred as (partner, force) and added by the owner
// after a barrier, the nearest lower range's first, each in the order it was
// deferred. Any split then gives bitwise the same sums.

#include <algorithm>
#include <cstdint>
#include <vector>

namespace shearbench::common {

class OwnerRanges {
 public:
  static constexpr std::size_t kBlock = 256;  // particles per block

  explicit OwnerRanges(int threads) : bounds_(static_cast<std::size_t>(threads) + 1, 0) {}

  [[nodiscard]] int threads() const noexcept { return static_cast<int>(bounds_.size()) - 1; }
  [[nodiscard]] std::size_t begin(int thread) const noexcept { return bounds_[static_cast<std::size_t>(thread)]; }
  [[nodiscard]] std::size_t end(int thread) const noexcept { return begin(thread + 1); }
  [[nodiscard]] static std::size_t blocks(std::size_t particles) noexcept { return (particles + kBlock - 1) / kBlock; }

  // The owner of particle j, which lies above thread's range.
  [[nodiscard]] int owner_above(int thread, std::size_t j) const noexcept {
    int owner = thread + 1;
    while (j >= end(owner)) ++owner;
    return owner;
  }

  // Equal numbers of blocks.
  void split_by_particles(std::size_t particles) {
    const std::size_t n_blocks = blocks(particles);
    const auto t_count = static_cast<std::size_t>(threads());
    for (std::size_t t = 0; t <= t_count; ++t) bounds_[t] = std::min(n_blocks * t / t_count * kBlock, particles);
  }

  // Boundary t (0 < t < threads) at the block boundary whose work_below(block)
  // (the work of the blocks below it, non-decreasing) is nearest target(t)
  // (non-decreasing in t).
  template <class WorkBelow, class Target>
  void split_by_work(std::size_t particles, WorkBelow&& work_below, Target&& target) {
    const std::size_t n_blocks = blocks(particles);
    std::fill(bounds_.begin(), bounds_.end(), particles);
    bounds_[0] = 0;
    std::size_t block = 0;
    for (int t = 1; t < threads(); ++t) {
      const double goal = target(t);
      while (block < n_blocks && work_below(block + 1) <= goal) ++block;
      // The nearer of the two block boundaries around the target.
      if (block < n_blocks && work_below(block + 1) - goal < goal - work_below(block)) ++block;
      bounds_[static_cast<std::size_t>(t)] = std::min(block * kBlock, particles);
    }
  }

 private:
  std::vector<std::size_t> bounds_;  // threads + 1
};

class DeferredForces {
 public:
  struct Force {
    std::uint32_t particle;
    double x, y, z;  // to add to the particle's net force
  };

  explicit DeferredForces(int threads) : threads_(static_cast<std::size_t>(threads)), lists_(threads_ * threads_) {}

  // Before source's pair loop: forget what it deferred last time.
  void clear(int source) {
    for (std::size_t owner = static_cast<std::size_t>(source) + 1; owner < threads_; ++owner) {
      lists_[static_cast<std::size_t>(source) * threads_ + owner].clear();
    }
  }

  // From source's pair loop: a force on particle j, which a higher range owns.
  void defer(const OwnerRanges& ranges, int source, std::uint32_t j, double x, double y, double z) {
    const auto owner = static_cast<std::size_t>(ranges.owner_above(source, j));
    lists_[static_cast<std::size_t>(source) * threads_ + owner].push_back({j, x, y, z});
  }

  // After the barrier, by the owner: add(force) for every force deferred to
  // it, the nearest lower range (which holds the higher rows) first.
  template <class Add>
  void apply(int owner, Add&& add) const {
    const auto o = static_cast<std::size_t>(owner);
    for (std::size_t source = o; source-- > 0;) {
      for (const Force& f : lists_[source * threads_ + o]) add(f);
    }
  }

 private:
  std::size_t threads_;
  std::vector<std::vector<Force>> lists_;  // [source * threads + owner]
};

}  // namespace shearbench::common
