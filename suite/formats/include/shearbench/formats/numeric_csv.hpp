#pragma once
// A CSV of numeric columns, header first (what the suite's series files are,
// and what a report writes for `shearbench analyse`). A column may be shorter
// than the others: its values end at its first empty field, and no value may
// follow one. Units: whatever the file's.

#include <filesystem>
#include <string>
#include <vector>

namespace shearbench {

struct NumericColumn {
  std::string name;
  std::vector<double> values;
};

// Throws std::invalid_argument naming the file, the line and the column for a
// missing header, a duplicate name, a row with more fields than the header, a
// field that is not a number, or a value after its column's end.
[[nodiscard]] std::vector<NumericColumn> read_numeric_csv(const std::filesystem::path& path);

}  // namespace shearbench
