#include <shearbench/formats/json_output.hpp>

#include <shearbench/build_info/build_facts.hpp>
#include <shearbench/build_info/git_revision.hpp>
#include <shearbench/io/openmp_defaults.hpp>
#include <shearbench/harness/scene_fields.hpp>

namespace shearbench {

nlohmann::json tensor_json(const Mat3& t) {
  return {{"xx", t(0, 0)}, {"yy", t(1, 1)}, {"zz", t(2, 2)}, {"xy", t(0, 1)}, {"xz", t(0, 2)}, {"yz", t(1, 2)}};
}

nlohmann::json scene_parameters_json(const ShearScene& scene) {
  nlohmann::json parameters = nlohmann::json::object();
  for (const SceneField& field : scene_fields()) {
    std::visit([&](const auto& value) { parameters[std::string(field.summary_key)] = value; }, field.value(scene));
  }
  return parameters;
}

nlohmann::json optional_json(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

nlohmann::json collision_parameters_json(const CollisionSetup& setup, double approach_speed) {
  return {{"ratio", setup.ratio},
          {"dt", setup.dt},
          {"model", to_string(setup.model)},
          {"kernel", setup.kernel},
          {"phase", setup.phase},
          {"scheme", to_string(setup.scheme)},
          {"approach_speed", approach_speed}};
}

nlohmann::json outcome_json(const std::optional<double>& contact_time, double restitution) {
  return {{"contact_time", optional_json(contact_time)},
          {"restitution", restitution},
          {"sticks", !contact_time.has_value()}};
}

nlohmann::json build_json() {
  return {{"git_revision", shearbench::git_revision()},
          {"compiler", std::string("g++ ") + __VERSION__},
          {"build_type", build_type()},
          {"flags", cxx_flags()}};
}

nlohmann::json openmp_json() {
  const OpenMPEnvironment& environment = openmp_environment();
  nlohmann::json settings = nlohmann::json::object();
  for (const OpenMPSetting& s : environment.settings) {
    settings[s.variable] = {{"value", s.value ? nlohmann::json(*s.value) : nlohmann::json(nullptr)},
                            {"source", std::string(to_string(s.source))}};
  }
  return {{"settings", settings},
          {"re_executed", environment.re_executed},
          {"note", environment.note.empty() ? nlohmann::json(nullptr) : nlohmann::json(environment.note)}};
}

}  // namespace shearbench
