#pragma once
// The contacts of a neighbour list about to be replaced (or of a loaded state),
// indexed by the lower particle id, so that a rebuild can carry each pair's
// force history over by particle ids: O(N + contacts) to build, a scan of the
// few contacts of one particle per look-up. Ids, not storage indices, because
// the storage order (and with it which particle of a pair owns the list entry)
// may change at the rebuild.

#include <cstdint>
#include <utility>
#include <vector>

#include <shearbench/physics/system_state.hpp>

namespace shearbench::common {

class HistoryIndex {
 public:
  // contacts: i < j < particles, any order.
  void assign(std::size_t particles, const std::vector<ContactRecord>& contacts) {
    start_.assign(particles + 1, 0);
    for (const ContactRecord& c : contacts) ++start_[c.i + 1];
    for (std::size_t p = 0; p < particles; ++p) start_[p + 1] += start_[p];
    fill_.assign(start_.begin(), start_.end() - 1);
    partner_.resize(contacts.size());
    for (const ContactRecord& c : contacts) partner_[fill_[c.i]++] = {c.j, c.force};
  }

  // The force of pair (lower, upper) if it was in contact, else nullptr.
  [[nodiscard]] const double* find(std::uint32_t lower, std::uint32_t upper) const noexcept {
    for (std::uint32_t k = start_[lower]; k < start_[lower + 1]; ++k) {
      if (partner_[k].first == upper) return &partner_[k].second;
    }
    return nullptr;
  }

 private:
  std::vector<std::uint32_t> start_;
  std::vector<std::uint32_t> fill_;
  std::vector<std::pair<std::uint32_t, double>> partner_;
};

}  // namespace shearbench::common
