#pragma once
// The parts of load() and save() that every neighbour-structure kernel shares:
// the check of a state to load, slots by particle id, the net forces of the
// loaded contacts, and the contacts and particles of a saved state (all of
// save() for a list kernel).

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

#include <shearbench/kernels/kernel.hpp>

namespace shearbench::common {

// Throws std::invalid_argument for a state no kernel can take: position and
// velocity arrays of different lengths, more particles than 32-bit ids hold, or
// a contact whose ids are not i < j < N.
inline void check_loadable(const SystemState& state) {
  const std::size_t n = state.size();
  if (state.velocity.size() != n) throw std::invalid_argument("state has mismatched position and velocity arrays");
  if (n >= std::size_t{0xffffffff}) throw std::invalid_argument("state has too many particles for 32-bit ids");
  for (const ContactRecord& c : state.contacts) {
    if (c.i >= c.j || c.j >= n) throw std::invalid_argument("state has a contact with invalid particle ids");
  }
}

// slot_of[id[k]] = k, for a permutation id.
[[nodiscard]] inline std::vector<std::uint32_t> slots_of(const std::vector<std::uint32_t>& id) {
  std::vector<std::uint32_t> slot_of(id.size());
  for (std::size_t k = 0; k < id.size(); ++k) slot_of[id[k]] = static_cast<std::uint32_t>(k);
  return slot_of;
}

// The net force on every slot at the loaded time, summed over the state's
// contacts in their order, as the oracle does, so that the first kick is
// bitwise the oracle's. position(k) is slot k's position.
template <class PositionOf>
[[nodiscard]] std::vector<Vec3> loaded_contact_forces(const SystemState& state, const LeesEdwardsBox& box,
                                                      double offset, const std::vector<std::uint32_t>& slot_of,
                                                      PositionOf&& position) {
  std::vector<Vec3> force(slot_of.size(), Vec3::Zero());
  for (const ContactRecord& c : state.contacts) {
    const std::uint32_t i = slot_of[c.i], j = slot_of[c.j];
    const Vec3 normal = minimum_image(box, offset, position(j) - position(i)).vector.normalized();
    force[i] -= c.force * normal;
    force[j] += c.force * normal;
  }
  return force;
}

// Whether a list kernel (which also keeps the non-affine displacement and
// build height of every slot) can continue from c: continues_from and those.
[[nodiscard]] inline bool continues_list(const KernelContinuation& c, std::string_view name, std::size_t n) {
  return continues_from(c, name, n) && c.build_height.size() == n && c.nonaffine_displacement.size() == n;
}

// A contact by particle ids, (lower, upper), for save().
[[nodiscard]] inline ContactRecord contact_by_ids(std::uint32_t a, std::uint32_t b, double force) noexcept {
  return {std::min(a, b), std::max(a, b), force};
}

// One storage slot of a list kernel as save() records it.
struct SavedSlot {
  std::uint32_t id;
  Vec3 position;
  Vec3 velocity;
  Vec3 force;  // net contact force
  Vec3 nonaffine_displacement;
  double build_height;
};

// save() of a list kernel (one that continues_list): the particles by id and
// the contacts (sorted by ids), and for a resume the n slots in storage order
// (slot(k) is slot k's SavedSlot), the build step and the build positions.
template <class SlotOf>
void save_list_state(SystemState& state, std::string_view kernel, std::uint64_t step, std::uint64_t build_step,
                     std::vector<ContactRecord> contacts, const std::vector<Vec3>& build_position, std::size_t n,
                     SlotOf&& slot) {
  state.step = step;
  state.position.resize(n);
  state.velocity.resize(n);
  state.contacts = std::move(contacts);
  KernelContinuation& c = state.continuation;
  c.kernel = kernel;
  c.build_step = build_step;
  c.id.resize(n);
  c.position.resize(n);
  c.velocity.resize(n);
  c.force.resize(n);
  c.nonaffine_displacement.resize(n);
  c.build_height.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const SavedSlot s = slot(k);
    state.position[s.id] = s.position;
    state.velocity[s.id] = s.velocity;
    c.id[k] = s.id;
    c.position[k] = s.position;
    c.velocity[k] = s.velocity;
    c.force[k] = s.force;
    c.nonaffine_displacement[k] = s.nonaffine_displacement;
    c.build_height[k] = s.build_height;
  }
  c.build_position = build_position;
}

}  // namespace shearbench::common
