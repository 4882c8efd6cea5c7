#include <shearbench/analysis/shear_accuracy.hpp>

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include <shearbench/harness/shear_run.hpp>

namespace shearbench {

MeanWithError block_mean(const std::vector<double>& values, int blocks) {
  if (blocks < 2 || values.size() < static_cast<std::size_t>(blocks)) {
    throw std::invalid_argument(
        fmt::format("block mean of {} samples in {} blocks: need at least 2 blocks and one "
                    "sample a block",
                    values.size(), blocks));
  }
  const std::size_t per_block = values.size() / static_cast<std::size_t>(blocks);
  std::vector<double> means(static_cast<std::size_t>(blocks), 0.0);
  for (std::size_t b = 0; b < means.size(); ++b) {
    for (std::size_t k = 0; k < per_block; ++k) means[b] += values[b * per_block + k];
    means[b] /= static_cast<double>(per_block);
  }
  MeanWithError result;
  for (const double m : means) result.mean += m / static_cast<double>(blocks);
  double variance = 0.0;
  for (const double m : means) variance += (m - result.mean) * (m - result.mean);
  variance /= static_cast<double>(blocks - 1);
  result.standard_error = std::sqrt(variance / static_cast<double>(blocks));
  return result;
}

namespace {

ShearAccuracyPoint run_one(const ShearAccuracyStudy& study, const ContactScheme& scheme, double dt,
                           const SystemState& initial) {
  ShearScene scene = study.scene;
  scene.scheme = scheme;
  scene.dt = dt;
  const double duration = study.strain / std::fabs(scene.shear_rate);
  scene.steps = static_cast<std::uint64_t>(std::llround(duration / dt));
  scene.sample_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(study.sample_interval / dt)));
  scene.warmup_steps = static_cast<std::uint64_t>(std::llround(study.warmup_strain / std::fabs(scene.shear_rate) / dt));
  const ShearResult result = run_shear(validate(scene), initial);
  std::vector<double> shear, pressure;
  for (const StressSample& s : result.samples) {
    if (s.step <= scene.warmup_steps) continue;
    const Mat3 total = s.collisional + s.streaming;
    shear.push_back(total(0, 2));
    pressure.push_back(-total.trace() / 3.0);
  }
  ShearAccuracyPoint point;
  point.scheme = std::string(to_string(scheme));
  point.dt = dt;
  point.shear_stress = block_mean(shear, study.blocks);
  point.pressure = block_mean(pressure, study.blocks);
  point.wall_seconds = result.wall_seconds;
  return point;
}

}  // namespace

std::vector<ShearAccuracyPoint> run_shear_accuracy(const ShearAccuracyStudy& study) {
  if (study.scene.shear_rate == 0.0) {
    throw std::invalid_argument(
        "shear rate gamma = 0 is out of range for the shear-box accuracy study: it needs "
        "a sheared box");
  }
  ShearScene packing_scene = study.scene;
  packing_scene.dt = study.reference_dt;
  const SystemState initial = initial_shear_state(validate(packing_scene));
  std::vector<ShearAccuracyPoint> points;
  points.push_back(run_one(study, study.reference_scheme, study.reference_dt, initial));
  points.back().reference = true;
  for (const std::string& name : study.schemes) {
    const ContactScheme scheme = parse_contact_scheme(name);
    for (const double dt : study.steps) points.push_back(run_one(study, scheme, dt, initial));
  }
  return points;
}

}  // namespace shearbench
