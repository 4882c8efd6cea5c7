#pragma once
// Input checks whose messages name the quantity, the value given and the range
// that would be accepted. All throw std::invalid_argument.

#include <string>
#include <string_view>

namespace shearbench {

// value > 0 and finite.
void require_positive(std::string_view name, double value);
// lo <= value <= hi (or lo < value where lower_open), and finite.
void require_range(std::string_view name, double value, double lo, double hi, bool lower_open = false,
                   bool upper_open = false);
// An integer count of at least `minimum`.
void require_at_least(std::string_view name, long long value, long long minimum);
// An integer in [lo, hi]: checked before it is narrowed to a smaller type, so
// that 4294967297 is refused rather than read as 1.
void require_integer_range(std::string_view name, long long value, long long lo, long long hi);

// Shortest round-trip text of a double, for messages.
[[nodiscard]] std::string format_value(double value);

}  // namespace shearbench
