// The list chassis's contract with a layout (common::ChassisLayout,
// kernels/common/list_chassis.hpp) is a concept: the kernels built on the
// chassis satisfy it, and a layout that lacks a part of the rebuild, or gives a
// part with the wrong signature, does not (so the chassis's static_assert
// would stop it at compile time).

#include <cstdint>

#include <gtest/gtest.h>

#include "aos/aos_kernel.hpp"
#include "common/list_chassis.hpp"
#include "common/list_system.hpp"

namespace shearbench {
namespace {

struct CompleteLayout {
  [[nodiscard]] std::size_t size() const { return 0; }
  [[nodiscard]] Vec3 position_of(std::size_t) const { return Vec3::Zero(); }
  [[nodiscard]] std::uint32_t id_of(std::size_t) const { return 0; }
  void swap_spares() {}
  void move_particles(int) {}
  [[nodiscard]] std::uint32_t old_partner(std::uint32_t) const { return 0; }
  [[nodiscard]] const double* old_force(std::uint32_t) const { return nullptr; }
  void resize_entries(std::size_t) {}
  void join_entries(int, std::size_t) {}
  void finish_rebuild() {}
};

struct WithoutFinish : CompleteLayout {
  void finish_rebuild(int) = delete;  // hides the base's: no finish_rebuild()
};

struct OldForceByValue : CompleteLayout {
  [[nodiscard]] double old_force(std::uint32_t) const { return 0.0; }  // no "not in contact"
};

static_assert(common::ChassisLayout<AosKernel>);
static_assert(common::ChassisLayout<common::ListSystem>);
static_assert(common::ChassisLayout<CompleteLayout>);
static_assert(!common::ChassisLayout<WithoutFinish>);
static_assert(!common::ChassisLayout<OldForceByValue>);

TEST(ListChassis, TheLayoutContractIsAConceptThatRefusesAnIncompleteLayout) {
  // The checks above are at compile time; this test reports that they compiled.
  SUCCEED();
}

}  // namespace
}  // namespace shearbench
