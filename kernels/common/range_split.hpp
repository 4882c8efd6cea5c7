#pragma once
// How a list kernel's particles are split into thread ranges (owner_ranges.hpp):
// the one policy of aos and the list kernels, for any thread count.
//
// At load, equal numbers of blocks. At every rebuild, by work: a list entry
// and a particle count one unit each (the pair loop's and the kick's), and
// each thread's share is its measured rate, units of work per second in its
// kick and pair loop since the last split, over the sum of the rates: equal
// time on every thread. The range that reads across a boundary pays for the
// other core's cache lines, and a core may be slower or shared; the rates see
// both. A share is kept within [0.7, 1.3] of an equal share, so that one
// disturbed measurement (another process on a core) cannot starve a thread.
// Any split gives bitwise the same results (owner_ranges.hpp); only the speed
// differs.

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "common/owner_ranges.hpp"

namespace shearbench::common {

class RangeSplit {
 public:
  explicit RangeSplit(int threads)
      : ranges_(threads),
        work_(static_cast<std::size_t>(threads), 0.0),
        busy_seconds_(static_cast<std::size_t>(threads), 0.0) {}

  [[nodiscard]] const OwnerRanges& ranges() const noexcept { return ranges_; }

  // Equal numbers of blocks; the measured rates are forgotten.
  void by_particles(std::size_t particles) {
    ranges_.split_by_particles(particles);
    std::fill(work_.begin(), work_.end(), 0.0);
    std::fill(busy_seconds_.begin(), busy_seconds_.end(), 0.0);
  }

  // By work over the CSR row starts of the list (row_start[n] entries).
  void by_work(const std::vector<std::uint32_t>& row_start) {
    const std::size_t n = row_start.size() - 1;
    const auto work_below = [&](std::size_t block) {
      const std::size_t p = std::min(block * OwnerRanges::kBlock, n);
      return static_cast<double>(row_start[p]) + static_cast<double>(p);
    };
    const double total = work_below(OwnerRanges::blocks(n));
    const std::vector<double> share = shares();
    std::vector<double> below(share.size() + 1, 0.0);  // the work target of each boundary
    for (std::size_t t = 0; t < share.size(); ++t) below[t + 1] = below[t] + share[t] * total;
    ranges_.split_by_work(n, work_below, [&](int boundary) { return below[static_cast<std::size_t>(boundary)]; });
    for (int t = 0; t < ranges_.threads(); ++t) {
      work_[static_cast<std::size_t>(t)] =
          work_below(block_at(ranges_.end(t))) - work_below(block_at(ranges_.begin(t)));
    }
    std::fill(busy_seconds_.begin(), busy_seconds_.end(), 0.0);
  }

  // Seconds `thread` spent in its kick and pair loop (range_step.hpp).
  void add_busy(int thread, double seconds) noexcept { busy_seconds_[static_cast<std::size_t>(thread)] += seconds; }

 private:
  [[nodiscard]] static std::size_t block_at(std::size_t particle) noexcept {
    return (particle + OwnerRanges::kBlock - 1) / OwnerRanges::kBlock;
  }

  // Each thread's share of the work: equal, or by the measured rates once
  // every thread has one.
  [[nodiscard]] std::vector<double> shares() const {
    const std::size_t threads = work_.size();
    std::vector<double> share(threads, 1.0 / static_cast<double>(threads));
    for (std::size_t t = 0; t < threads; ++t) {
      if (!(work_[t] > 0.0 && busy_seconds_[t] > 0.0)) return share;
    }
    std::vector<double> rate(threads);
    for (std::size_t t = 0; t < threads; ++t) rate[t] = work_[t] / busy_seconds_[t];
    const double all = std::accumulate(rate.begin(), rate.end(), 0.0);
    const double equal = 1.0 / static_cast<double>(threads);
    for (std::size_t t = 0; t < threads; ++t) share[t] = std::clamp(rate[t] / all, 0.7 * equal, 1.3 * equal);
    const double sum = std::accumulate(share.begin(), share.end(), 0.0);
    for (double& s : share) s /= sum;
    return share;
  }

  OwnerRanges ranges_;
  std::vector<double> work_;          // of each range at the split
  std::vector<double> busy_seconds_;  // kick and pair loop since the split, per thread
};

}  // namespace shearbench::common
