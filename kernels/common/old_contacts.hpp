#pragma once
// Where a rebuild finds the force history of the pairs it lists: in a loaded
// state's contacts (HistoryIndex, by particle ids), or, at a step's rebuild,
// in the list being replaced, which stays intact until the new rows are
// joined. The old list's row of a pair is the lower of the two particles' old
// storage slots: the slot of every id is recorded (by the threads, each for
// its slice) before the particles move, so the look-up needs no copy of the
// old contacts and no index to build. Either source gives a pair the same
// force.

#include <algorithm>
#include <cstdint>
#include <vector>

#include <shearbench/physics/system_state.hpp>

#include "common/history_index.hpp"

namespace shearbench::common {

class OldContacts {
 public:
  // The next rebuild reads `contacts` (i < j < particles).
  void use_records(std::size_t particles, const std::vector<ContactRecord>& contacts) {
    index_.assign(particles, contacts);
    slot_.resize(particles);
    from_list_ = false;
  }
  // The next rebuild reads the list that is current when it starts.
  void use_list(std::size_t particles) {
    slot_.resize(particles);
    from_list_ = true;
  }

  // Before the particles move: particle `id` is in storage slot k.
  void record_slot(std::size_t k, std::uint32_t id) noexcept { slot_[id] = static_cast<std::uint32_t>(k); }

  // The force of the pair of particles id_a and id_b if it was in contact,
  // else nullptr. row_start is the old list's CSR; partner_of(e) the partner
  // slot of its entry e, force_of(e) its force or nullptr if out of contact.
  template <class PartnerOf, class ForceOf>
  [[nodiscard]] const double* find(std::uint32_t id_a, std::uint32_t id_b, const std::uint32_t* row_start,
                                   PartnerOf&& partner_of, ForceOf&& force_of) const {
    if (!from_list_) return index_.find(std::min(id_a, id_b), std::max(id_a, id_b));
    const std::uint32_t a = slot_[id_a], b = slot_[id_b];
    const std::uint32_t row = std::min(a, b), partner = std::max(a, b);
    for (std::uint32_t e = row_start[row]; e < row_start[row + 1]; ++e) {
      if (partner_of(e) == partner) return force_of(e);
    }
    return nullptr;
  }

 private:
  bool from_list_ = false;
  HistoryIndex index_;
  std::vector<std::uint32_t> slot_;  // old storage slot by id
};

}  // namespace shearbench::common
