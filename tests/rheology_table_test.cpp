// The study table of `shearbench rheology` (points.csv) on the tiny study of
// tests/data: the inertial number and mu agree with the table's own pressure
// and shear stress, their standard errors follow the documented propagation,
// and every row names the build that computed it.

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_command.hpp"

namespace shearbench {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::vector<std::map<std::string, std::string>> read_table(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = split(line);
    EXPECT_EQ(fields.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t k = 0; k < header.size() && k < fields.size(); ++k) row[header[k]] = fields[k];
    rows.push_back(row);
  }
  return rows;
}

TEST(RheologyTable, InertialNumberMuAndTheBuildOfEveryPoint) {
  const std::filesystem::path out =
      std::filesystem::path(::testing::TempDir()) / ("shearbench-rheology-table-" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const std::string study = std::string(SHEARBENCH_SOURCE_DIR) + "/tests/data/tiny_study.toml";
  const test::CommandOutcome run = test::run_shell(std::string(SHEARBENCH_EXECUTABLE) + " rheology " + study +
                                                   " --quiet --out " + out.string() + " 2>&1");
  ASSERT_EQ(run.status, 0) << run.output;
  const test::CommandOutcome version = test::run_shell(std::string(SHEARBENCH_EXECUTABLE) + " --version");
  const std::size_t at = version.output.find("git revision ");
  ASSERT_NE(at, std::string::npos) << version.output;
  const std::string revision = version.output.substr(at + 13, version.output.find('\n', at) - at - 13);
  const std::string first_line = version.output.substr(0, version.output.find('\n'));  // "shearbench VERSION"
  const std::string this_build = first_line.substr(first_line.find(' ') + 1) + " " + revision;

  const auto rows = read_table(out / "points.csv");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) {
    const auto number = [&](const char* name) {
      EXPECT_FALSE(row.at(name).empty()) << name << " of " << row.at("point");
      return std::stod(row.at(name));
    };
    // I = gamma d / sqrt(p / rho_p) = 1 / sqrt(P*), P* = p / (rho_p d^2 gamma^2).
    EXPECT_NEAR(number("inertial_number"), 1.0 / std::sqrt(number("P_dimensionless")),
                1e-8 * number("inertial_number"));
    // mu = sigma_xz / p for gamma > 0, which is the stress ratio.
    EXPECT_NEAR(number("mu"), number("stress_ratio"), 1e-8 * std::fabs(number("mu")));
    EXPECT_GT(number("mu"), 0.0);
    const double pressure = -(number("sigma_xx") + number("sigma_yy") + number("sigma_zz")) / 3.0;
    const double pressure_se = (number("sigma_xx_se") + number("sigma_yy_se") + number("sigma_zz_se")) / 3.0;
    EXPECT_NEAR(number("mu_se"), std::hypot(number("sigma_xz_se") / pressure, number("mu") * pressure_se / pressure),
                1e-6 * number("mu_se"));
    EXPECT_NEAR(number("inertial_number_se"), 0.5 * number("inertial_number") * pressure_se / pressure,
                1e-6 * number("inertial_number_se"));
    EXPECT_EQ(row.at("builds"), this_build);

    std::ifstream summary_file(out / row.at("point") / "summary.json");
    const nlohmann::json provenance = nlohmann::json::parse(summary_file)["provenance"];
    EXPECT_EQ(provenance["git_revision"], revision);
  }
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace shearbench
