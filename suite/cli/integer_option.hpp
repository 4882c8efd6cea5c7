#pragma once
// Integer options read as decimal on their text before CLI11 converts them.
// CLI11 converts with strtoull/strtoll in base 0, which turns "-1" into
// 2^64 - 1 for an unsigned option and reads a leading zero as octal ("0256" is
// 174): so every integer option of every command takes
// ->transform(integer_in(...)), which checks the text is a decimal integer in
// the range and hands CLI11 its canonical decimal form (no sign, no leading
// zeros), which base 0 reads as decimal.

#include <charconv>
#include <cstdint>
#include <limits>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

namespace shearbench::cli {

// The name every integer option's validator has (CLI11 finds it by this name).
inline constexpr const char* kDecimalIntegerValidator = "decimal integer";

// Accepts a decimal integer in [lo, hi] and rewrites it in canonical decimal
// (with ->transform; ->check would discard the rewrite); the message names the
// value and the range.
inline CLI::Validator integer_in(const std::string& name, std::uint64_t lo,
                                 std::uint64_t hi = std::numeric_limits<std::uint64_t>::max()) {
  return CLI::Validator(
      [name, lo, hi](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const char* first = text.data();
        const char* last = text.data() + text.size();
        if (first != last && *first == '+') ++first;
        const auto [end, error] = std::from_chars(first, last, value);
        const bool digits = first != last && end == last && error == std::errc();
        if (!digits || value < lo || value > hi) {
          return fmt::format("{} = {} is out of range: it must be an integer in [{}, {}]", name, text, lo, hi);
        }
        text = std::to_string(value);
        return {};
      },
      fmt::format("INT in [{}, {}]", lo, hi), kDecimalIntegerValidator);
}

// The same for an int option (counts and thread numbers): [lo, INT_MAX].
inline CLI::Validator int_in(const std::string& name, int lo) {
  return integer_in(name, static_cast<std::uint64_t>(lo), static_cast<std::uint64_t>(std::numeric_limits<int>::max()));
}

}  // namespace shearbench::cli
