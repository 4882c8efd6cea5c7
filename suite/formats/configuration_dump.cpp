#include "shearbench/formats/configuration_dump.hpp"

#include <exception>
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include <shearbench/physics/lees_edwards.hpp>

namespace shearbench {

std::string extended_xyz_frame(const ShearScene& scene, const SystemState& state) {
  const LeesEdwardsBox box = scene.kernel_setup().box;
  const double time = static_cast<double>(state.step) * scene.dt;
  const double offset = box.offset(state.step, scene.dt);
  const std::size_t n = state.size();
  // Net contact force and contact count per particle from the contact list:
  // the force on j is +f n, on i -f n, n along the minimum image of x_j - x_i.
  std::vector<Vec3> force(n, Vec3::Zero());
  std::vector<int> contacts(n, 0);
  for (const ContactRecord& c : state.contacts) {
    const Separation sep = minimum_image(box, offset, state.position[c.j] - state.position[c.i]);
    const Vec3 normal = sep.vector / sep.vector.norm();
    force[c.i] -= c.force * normal;
    force[c.j] += c.force * normal;
    ++contacts[c.i];
    ++contacts[c.j];
  }
  const double side = box.side;
  std::string frame = fmt::format(
      "{}\nLattice=\"{:.17g} 0 0 0 {:.17g} 0 {:.17g} 0 {:.17g}\" "
      "Properties=species:S:1:pos:R:3:id:I:1:radius:R:1:velo:R:3:forces:R:3:contacts:I:1 "
      "Time={:.17g} step={} strain={:.17g} pbc=\"T T T\"\n",
      n, side, side, offset, side, time, state.step, scene.shear_rate * time);
  const double half_kick = 0.5 * scene.dt / scene.mass;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = state.position[i];
    const Vec3 v = state.velocity[i] + half_kick * force[i];  // v(t) from v(t - dt/2)
    const Vec3& f = force[i];
    frame += fmt::format("X {:.17g} {:.17g} {:.17g} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {}\n",
                         x.x(), x.y(), x.z(), i, scene.radius, v.x(), v.y(), v.z(), f.x(), f.y(), f.z(), contacts[i]);
  }
  return frame;
}

void validate_configuration_dump(std::uint64_t every, const std::filesystem::path& out, std::uint64_t steps) {
  if (every == 0) return;
  if (out.empty()) {
    throw std::invalid_argument(fmt::format(
        "dump every = {} needs an output folder (shear --out DIR) to write configurations.xyz into", every));
  }
  if (every > steps) {
    throw std::invalid_argument(
        fmt::format("dump every = {} is out of range: it must be in [1, steps = {}] (or 0 for no dump)", every, steps));
  }
}

namespace {

// Byte length of the leading frames of an extended XYZ file whose step is at
// most `last_step`, and the step of the last of them. A frame cut short (a
// kill while writing) ends the scan.
std::pair<std::uintmax_t, std::optional<std::uint64_t>> frames_up_to(const std::filesystem::path& file,
                                                                     std::uint64_t last_step) {
  std::ifstream in(file, std::ios::binary);
  std::uintmax_t kept = 0;
  std::optional<std::uint64_t> kept_step;
  std::string count, header, line;
  while (std::getline(in, count) && std::getline(in, header)) {
    const std::size_t at = header.find(" step=");
    if (at == std::string::npos) break;
    std::uint64_t step = 0;
    try {
      step = std::stoull(header.substr(at + 6));
    } catch (const std::exception&) {
      break;
    }
    std::size_t atoms = 0;
    try {
      atoms = std::stoull(count);
    } catch (const std::exception&) {
      break;
    }
    std::size_t read = 0;
    while (read < atoms && std::getline(in, line) && !in.eof()) ++read;
    if (read < atoms || step > last_step) break;
    kept = static_cast<std::uintmax_t>(in.tellg());
    kept_step = step;
  }
  return {kept, kept_step};
}

}  // namespace

ConfigurationDump::ConfigurationDump(std::filesystem::path path, const ShearScene& scene, std::uint64_t every,
                                     const SystemState& state, bool resuming)
    : path_(std::move(path)), scene_(scene), every_(every), uncaught_(std::uncaught_exceptions()) {
  if (every_ == 0) return;
  partial_ = path_;
  partial_ += ".partial";
  if (resuming) {
    // A finished run resumed again continues from its complete dump.
    if (!std::filesystem::exists(partial_) && std::filesystem::exists(path_)) std::filesystem::rename(path_, partial_);
    if (std::filesystem::exists(partial_)) {
      const auto [bytes, step] = frames_up_to(partial_, state.step);
      std::filesystem::resize_file(partial_, bytes);
      last_step_ = step;
    }
  } else {
    std::ofstream truncate(partial_, std::ios::binary | std::ios::trunc);
    if (!truncate) throw std::runtime_error(fmt::format("cannot write the configuration dump {}", partial_.string()));
  }
  if (due(state.step) && (!last_step_ || state.step > *last_step_)) write(state);
}

ConfigurationDump::~ConfigurationDump() {
  // Unwinding from a failure: the run wrote no results, so no dump either.
  if (every_ != 0 && !finished_ && std::uncaught_exceptions() > uncaught_) {
    std::error_code ignored;
    std::filesystem::remove(partial_, ignored);
  }
}

void ConfigurationDump::write(const SystemState& state) {
  if (every_ == 0) return;
  std::ofstream out(partial_, std::ios::binary | std::ios::app);
  out << extended_xyz_frame(scene_, state);
  out.flush();
  if (!out) throw std::runtime_error(fmt::format("cannot write the configuration dump {}", partial_.string()));
  last_step_ = state.step;
}

void ConfigurationDump::finish() {
  if (every_ == 0 || finished_) return;
  std::filesystem::rename(partial_, path_);
  finished_ = true;
}

}  // namespace shearbench
