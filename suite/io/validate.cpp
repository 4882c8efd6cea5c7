#include <shearbench/io/validate.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace shearbench {

std::string format_value(double value) { return fmt::format("{}", value); }

void require_positive(std::string_view name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(fmt::format("{} = {} is out of range: it must be a finite number > 0", name, value));
  }
}

void require_range(std::string_view name, double value, double lo, double hi, bool lower_open, bool upper_open) {
  const bool below = lower_open ? !(value > lo) : !(value >= lo);
  const bool above = upper_open ? !(value < hi) : !(value <= hi);
  if (below || above || !std::isfinite(value)) {
    throw std::invalid_argument(fmt::format("{} = {} is out of range: it must be in {}{:.6g}, {:.6g}{}", name, value,
                                            lower_open ? "(" : "[", lo, hi, upper_open ? ")" : "]"));
  }
}

void require_at_least(std::string_view name, long long value, long long minimum) {
  if (value < minimum) {
    throw std::invalid_argument(fmt::format("{} = {} is out of range: it must be at least {}", name, value, minimum));
  }
}

void require_integer_range(std::string_view name, long long value, long long lo, long long hi) {
  if (value < lo || value > hi) {
    throw std::invalid_argument(
        fmt::format("{} = {} is out of range: it must be an integer in [{}, {}]", name, value, lo, hi));
  }
}

}  // namespace shearbench
