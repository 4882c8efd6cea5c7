#pragma once
// The two normal contact models (reference/PHYSICS.md section 2). Units: see
// units.hpp.

#include <string_view>

namespace shearbench {

enum class ContactModel {
  series,    // spring and dashpot in series (Maxwell): df/dt = K v_n - f/T_r
  parallel,  // spring and dashpot in parallel (Kelvin-Voigt): f = K delta + R v_n
};

[[nodiscard]] constexpr std::string_view to_string(ContactModel model) noexcept {
  return model == ContactModel::series ? "series" : "parallel";
}

}  // namespace shearbench
