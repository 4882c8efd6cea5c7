#include <shearbench/runs/rheology_study.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <toml++/toml.h>

#include <shearbench/physics/contact_scheme.hpp>
#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/kernels/registry.hpp>
#include <shearbench/io/read_file.hpp>

namespace shearbench {
namespace {

// The [study] table's lines and the rest of the file, each with the other's
// lines blanked, so that both parsers report the file's own line numbers.
struct SplitText {
  std::string scene;
  std::string study;
  bool found = false;
};

SplitText split_study_table(std::string_view text) {
  SplitText split;
  bool inside = false;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    const std::string_view line = text.substr(begin, end - begin);
    const std::size_t first = line.find_first_not_of(" \t");
    if (first != std::string_view::npos && line[first] == '[') {
      const std::string_view header = line.substr(first);
      inside = header.starts_with("[study]");
      split.found = split.found || inside;
    }
    (inside ? split.study : split.scene) += line;
    split.scene += '\n';
    split.study += '\n';
    begin = end + 1;
  }
  return split;
}

std::vector<double> numbers(const toml::table& study, std::string_view key, const std::string& origin, bool required) {
  const toml::node* node = study.get(key);
  if (!node) {
    if (required)
      throw std::invalid_argument(fmt::format("{}: missing key 'study.{}' (an array of numbers)", origin, key));
    return {};
  }
  const toml::array* array = node->as_array();
  if (!array || array->empty()) {
    throw std::invalid_argument(fmt::format("{}: study.{} must be a non-empty array of numbers", origin, key));
  }
  std::vector<double> values;
  for (const toml::node& element : *array) {
    if (auto v = element.value_exact<double>()) {
      values.push_back(*v);
    } else if (auto i = element.value_exact<std::int64_t>()) {
      values.push_back(static_cast<double>(*i));
    } else {
      throw std::invalid_argument(fmt::format("{}: study.{} holds a value that is not a number", origin, key));
    }
  }
  return values;
}

// A non-empty array of strings, each one of `allowed` (listed in the message);
// an absent key gives {}.
std::vector<std::string> names(const toml::table& study, std::string_view key, const std::vector<std::string>& allowed,
                               const std::string& origin) {
  const toml::node* node = study.get(key);
  if (!node) return {};
  std::string listed;
  for (const std::string& name : allowed) listed += (listed.empty() ? "" : ", ") + name;
  const toml::array* array = node->as_array();
  if (!array || array->empty()) {
    throw std::invalid_argument(
        fmt::format("{}: study.{} must be a non-empty array of names (allowed: {})", origin, key, listed));
  }
  std::vector<std::string> values;
  for (const toml::node& element : *array) {
    const auto value = element.value_exact<std::string>();
    if (!value) {
      throw std::invalid_argument(
          fmt::format("{}: study.{} holds a value that is not a string (allowed: {})", origin, key, listed));
    }
    if (std::find(allowed.begin(), allowed.end(), *value) == allowed.end()) {
      throw std::invalid_argument(
          fmt::format("{}: study.{} = \"{}\" is unknown: choose one of {}", origin, key, *value, listed));
    }
    values.push_back(*value);
  }
  return values;
}

double number(const toml::table& study, std::string_view key, double fallback, const std::string& origin) {
  const toml::node* node = study.get(key);
  if (!node) return fallback;
  if (auto v = node->value_exact<double>()) return *v;
  if (auto i = node->value_exact<std::int64_t>()) return static_cast<double>(*i);
  throw std::invalid_argument(fmt::format("{}: study.{} has the wrong type: expected a number", origin, key));
}

std::string point_id(double phi, double e, double shear_rate, std::uint64_t seed) {
  return fmt::format("phi{:.4g}-e{:.4g}-g{:.4g}-s{}", phi, e, shear_rate, seed);
}

// The id's suffix for the axes that list more than one value, so that a study
// without them keeps its ids (and folders).
std::string variant_suffix(bool time_steps, double dt_over_time_unit, bool schemes, std::string_view scheme,
                           bool kernels, std::string_view kernel) {
  std::string suffix;
  if (time_steps) suffix += fmt::format("-dt{:.4g}", dt_over_time_unit);
  if (schemes) suffix += fmt::format("-{}", scheme);
  if (kernels) suffix += fmt::format("-{}", kernel);
  return suffix;
}

}  // namespace

RheologyStudy parse_rheology_study(std::string_view text, const std::string& origin) {
  const SplitText split = split_study_table(text);
  if (!split.found) throw std::invalid_argument(fmt::format("{}: missing table [study] (the grid of points)", origin));
  const Scene base = parse_scene(split.scene, origin);
  if (base.kind != SceneKind::shear) {
    throw std::invalid_argument(fmt::format("{}: kind = \"collision\": a rheology study is of shear scenes", origin));
  }
  toml::table root;
  try {
    root = toml::parse(split.study, origin);
  } catch (const toml::parse_error& error) {
    const auto& where = error.source().begin;
    throw std::invalid_argument(
        fmt::format("{}:{}:{}: {}", origin, where.line, where.column, std::string(error.description())));
  }
  const toml::table& study = *root["study"].as_table();
  static const std::set<std::string_view> allowed{"volume_fractions", "restitutions",  "shear_rates", "seeds",
                                                  "time_steps",       "schemes",       "kernels",     "strain",
                                                  "sample_strain",    "window_strain", "snapshots"};
  for (const auto& [key, node] : study) {
    if (!allowed.contains(key.str())) {
      throw std::invalid_argument(fmt::format(
          "{}: unknown key 'study.{}' (allowed here: volume_fractions, restitutions, shear_rates, seeds, time_steps, "
          "schemes, kernels, strain, sample_strain, window_strain, snapshots)",
          origin, key.str()));
    }
  }
  std::vector<std::string> scheme_names, kernel_names;
  for (const NamedScheme& s : kContactSchemes) scheme_names.emplace_back(s.name);
  for (const KernelInfo& k : registered_kernels()) kernel_names.emplace_back(k.name);
  std::vector<std::string> schemes = names(study, "schemes", scheme_names, origin);
  if (schemes.empty()) schemes.emplace_back(to_string(base.shear.scheme));
  std::vector<std::string> kernels = names(study, "kernels", kernel_names, origin);
  if (kernels.empty()) {
    if (!base.kernel) {
      throw std::invalid_argument(
          fmt::format("{}: missing key 'run.kernel' (or study.kernels): a study pins its kernel so that every point "
                      "and every resume runs the same one",
                      origin));
    }
    kernels.push_back(base.shear.kernel);
  }
  const std::vector<double> fractions = numbers(study, "volume_fractions", origin, true);
  std::vector<double> rates = numbers(study, "shear_rates", origin, true);
  // Points of one phi and e in increasing shear rate, so that tables and plots
  // read in that order whatever the file's.
  std::sort(rates.begin(), rates.end());
  std::vector<double> restitutions = numbers(study, "restitutions", origin, false);
  std::vector<double> seed_values = numbers(study, "seeds", origin, false);
  std::vector<double> time_steps = numbers(study, "time_steps", origin, false);
  const double strain = number(study, "strain", NAN, origin);
  const double sample_strain = number(study, "sample_strain", 0.01, origin);
  const double window_strain = number(study, "window_strain", 0.5, origin);
  const double snapshots = number(study, "snapshots", 10, origin);
  const auto require = [&](bool ok, std::string_view key, double value, std::string_view range) {
    if (!ok)
      throw std::invalid_argument(fmt::format("{}: study.{} = {} is out of range: {}", origin, key, value, range));
  };
  require(std::isfinite(strain) && strain > 0, "strain", strain, "it must be a positive number (required)");
  require(std::isfinite(sample_strain) && sample_strain > 0 && sample_strain <= strain, "sample_strain", sample_strain,
          "it must be in (0, strain]");
  require(std::isfinite(window_strain) && window_strain >= sample_strain && window_strain <= strain, "window_strain",
          window_strain, "it must be in [sample_strain, strain]");
  require(snapshots >= 1 && snapshots <= 1000 && snapshots == std::floor(snapshots), "snapshots", snapshots,
          "it must be a whole number from 1 to 1000");
  for (const double rate : rates) {
    require(std::isfinite(rate) && rate != 0.0, "shear_rates", rate, "every shear rate must be finite and non-zero");
  }
  for (const double e : restitutions) {
    require(e > 0.0 && e < 1.0, "restitutions", e, "every restitution must be in (0, 1)");
  }
  for (const double s : seed_values) {
    require(s >= 0 && s == std::floor(s) && s < 9.007199254740992e15, "seeds", s,
            "every seed must be a whole number from 0 to 2^53");
  }
  for (const double dt : time_steps) {
    require(std::isfinite(dt) && dt > 0.0, "time_steps", dt,
            "every time step must be positive (the stability limit is checked per point)");
  }
  if (seed_values.empty()) seed_values.push_back(static_cast<double>(base.shear.seed));
  if (time_steps.empty()) time_steps.push_back(base.shear.dt);

  RheologyStudy result;
  result.name = base.name;
  result.output = base.output;
  result.source = std::string(text);
  const ShearScene& scene0 = base.shear;
  const double time_unit = scene0.spring_time();
  std::set<std::string> ids;
  // The innermost axes in one list (time step, scheme, kernel, then seed), so
  // that a study without the first three runs its points as before.
  struct Variant {
    double dt;
    std::string scheme;
    std::string kernel;
    double seed;
  };
  std::vector<Variant> variants;
  for (const double dt : time_steps)
    for (const std::string& scheme : schemes)
      for (const std::string& kernel : kernels)
        for (const double seed : seed_values) variants.push_back({dt, scheme, kernel, seed});
  for (const double phi : fractions) {
    for (std::size_t ei = 0; ei < std::max<std::size_t>(restitutions.size(), 1); ++ei) {
      for (const double rate : rates) {
        for (const Variant& variant : variants) {
          const double seed = variant.seed;
          ShearScene scene = scene0;
          scene.dt = variant.dt;
          scene.scheme = parse_contact_scheme(variant.scheme);
          // The point's own kernel, pinned by the study file: every resume of
          // its folder runs it.
          scene.kernel = variant.kernel;
          scene.volume_fraction = phi;
          scene.shear_rate = rate;
          scene.seed = static_cast<std::uint64_t>(seed);
          double restitution = 0.0;
          if (!restitutions.empty()) {
            restitution = restitutions[ei];
            const double ratio = scene.model == ContactModel::series
                                     ? reference::series_ratio_for_restitution(restitution)
                                     : reference::parallel_ratio_for_restitution(restitution);
            scene.law = ContactLaw::from_ratio(scene.law.stiffness, ratio, scene.mass, scene.law.contact_distance);
          } else {
            const double ratio = scene.law.ratio(scene.mass);
            restitution = scene.model == ContactModel::series ? reference::series_collision(ratio).restitution
                                                              : reference::parallel_collision(ratio).restitution;
          }
          const double strain_per_step = std::fabs(rate) * scene.dt;
          scene.steps = static_cast<std::uint64_t>(std::ceil(strain / strain_per_step - 1e-9));
          scene.warmup_steps = 0;
          scene.sample_every = std::max<std::uint64_t>(1, std::llround(sample_strain / strain_per_step));
          const std::uint64_t window_steps = std::max<std::uint64_t>(1, std::llround(window_strain / strain_per_step));
          const std::string id = point_id(phi, restitution, rate * time_unit, scene.seed) +
                                 variant_suffix(time_steps.size() > 1, variant.dt / time_unit, schemes.size() > 1,
                                                variant.scheme, kernels.size() > 1, variant.kernel);
          if (!ids.insert(id).second) {
            throw std::invalid_argument(fmt::format("{}: the grid holds point {} twice", origin, id));
          }
          // Each point's scene is checked here, once: a bad grid is refused
          // before any point runs, and the runs take the checked scene.
          std::optional<CheckedShearScene> checked;
          try {
            checked = validate(scene);
          } catch (const std::invalid_argument& error) {
            throw std::invalid_argument(fmt::format("{}: point {}: {}", origin, id, error.what()));
          }
          result.points.push_back({id, *checked, restitution, strain, window_steps,
                                   std::max<std::uint64_t>(1, window_steps / static_cast<std::uint64_t>(snapshots))});
        }
      }
    }
  }
  return result;
}

RheologyStudy load_rheology_study(const std::filesystem::path& path) {
  return parse_rheology_study(read_file_whole(path, "study file"), path.string());
}

}  // namespace shearbench
