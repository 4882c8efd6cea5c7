#pragma once
// The packing a shear run starts from (shearbench/harness/packing.hpp describes both).

#include <optional>
#include <string>
#include <string_view>

namespace shearbench {

enum class InitialState { fcc, random };

[[nodiscard]] std::string to_string(InitialState initial);
// "fcc" or "random"; nothing for any other name.
[[nodiscard]] std::optional<InitialState> initial_state_from_name(std::string_view name);

}  // namespace shearbench
