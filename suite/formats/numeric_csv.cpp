#include <shearbench/formats/numeric_csv.hpp>

#include <charconv>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

#include <shearbench/io/read_file.hpp>

namespace shearbench {
namespace {

std::vector<std::string> fields_of(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::stringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

}  // namespace

std::vector<NumericColumn> read_numeric_csv(const std::filesystem::path& path) {
  std::istringstream file(read_file_whole(path, "CSV file"));
  std::string line;
  if (!std::getline(file, line) || line.empty()) {
    throw std::invalid_argument(fmt::format("{}: no header line (the column names, comma-separated)", path.string()));
  }
  if (line.back() == '\r') line.pop_back();
  std::vector<NumericColumn> columns;
  std::set<std::string> names;
  for (const std::string& name : fields_of(line)) {
    if (name.empty() || !names.insert(name).second) {
      throw std::invalid_argument(
          fmt::format("{}:1: column name '{}' is {}", path.string(), name, name.empty() ? "empty" : "repeated"));
    }
    columns.push_back({name, {}});
  }
  std::vector<bool> ended(columns.size(), false);
  for (int number = 2; std::getline(file, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> fields = fields_of(line);
    if (fields.size() > columns.size()) {
      throw std::invalid_argument(fmt::format("{}:{}: {} fields, but the header names {} columns", path.string(),
                                              number, fields.size(), columns.size()));
    }
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const std::string_view text = c < fields.size() ? std::string_view(fields[c]) : std::string_view();
      if (text.empty()) {
        ended[c] = true;
        continue;
      }
      if (ended[c]) {
        throw std::invalid_argument(
            fmt::format("{}:{}: column '{}' has a value after an empty field (a column ends "
                        "at its first empty field)",
                        path.string(), number, columns[c].name));
      }
      double value = 0.0;
      const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (error != std::errc() || end != text.data() + text.size()) {
        throw std::invalid_argument(
            fmt::format("{}:{}: column '{}' = '{}' is not a number", path.string(), number, columns[c].name, text));
      }
      columns[c].values.push_back(value);
    }
  }
  return columns;
}

}  // namespace shearbench
