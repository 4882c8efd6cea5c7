#include <shearbench/runs/rheology_point.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <shearbench/build_info/build_facts.hpp>
#include <shearbench/build_info/git_revision.hpp>
#include <shearbench/io/atomic_file.hpp>
#include <shearbench/io/read_file.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/analysis/order_parameter.hpp>
#include <shearbench/analysis/shear_band.hpp>
#include <shearbench/analysis/statistics.hpp>
#include <shearbench/formats/json_output.hpp>
#include <shearbench/runs/run_driver.hpp>

namespace shearbench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// JSON has no NaN: nlohmann writes it as null, and null reads back as NaN here.
double number_or_nan(const nlohmann::json& value) { return value.is_number() ? value.get<double>() : kNaN; }

struct Window {
  std::uint64_t start_step = 0, end_step = 0;
  std::vector<ProfileBin> bins;
  double q6 = 0.0, translational = 0.0;
};

// Velocity profile of one window: each snapshot's bin means, averaged over the
// snapshots, with the standard error from their scatter.
struct WindowAccumulator {
  std::uint64_t start_step = 0;
  std::vector<double> sum, sum_squares;
  std::vector<std::uint64_t> snapshots, particles;

  void reset(std::size_t bins, std::uint64_t start) {
    start_step = start;
    sum.assign(bins, 0.0);
    sum_squares.assign(bins, 0.0);
    snapshots.assign(bins, 0);
    particles.assign(bins, 0);
  }
  void add(const SystemState& state, double side) {
    const std::size_t bins = sum.size();
    std::vector<double> velocity(bins, 0.0);
    std::vector<std::uint64_t> count(bins, 0);
    for (std::size_t p = 0; p < state.position.size(); ++p) {
      const auto bin =
          std::min(bins - 1, static_cast<std::size_t>(state.position[p].z() / side * static_cast<double>(bins)));
      velocity[bin] += state.velocity[p].x();
      ++count[bin];
    }
    for (std::size_t b = 0; b < bins; ++b) {
      if (count[b] == 0) continue;
      const double mean = velocity[b] / static_cast<double>(count[b]);
      sum[b] += mean;
      sum_squares[b] += mean * mean;
      ++snapshots[b];
      particles[b] += count[b];
    }
  }
  [[nodiscard]] std::vector<ProfileBin> bins() const {
    std::vector<ProfileBin> out(sum.size(), ProfileBin{kNaN, kNaN, 0});
    for (std::size_t b = 0; b < sum.size(); ++b) {
      if (snapshots[b] == 0) continue;
      const double n = static_cast<double>(snapshots[b]);
      const double mean = sum[b] / n;
      const double variance = n > 1 ? std::max(0.0, (sum_squares[b] - n * mean * mean) / (n - 1)) : kNaN;
      out[b] = {mean, std::sqrt(variance / n), particles[b]};
    }
    return out;
  }
};

nlohmann::json to_json(const Window& w) {
  nlohmann::json bins = nlohmann::json::array();
  for (const ProfileBin& b : w.bins) bins.push_back({b.velocity, b.standard_error, b.count});
  return {{"start_step", w.start_step},
          {"end_step", w.end_step},
          {"q6", w.q6},
          {"translational", w.translational},
          {"bins", bins}};
}

Window window_from_json(const nlohmann::json& j) {
  Window w;
  w.start_step = j.at("start_step").get<std::uint64_t>();
  w.end_step = j.at("end_step").get<std::uint64_t>();
  w.q6 = number_or_nan(j.at("q6"));
  w.translational = number_or_nan(j.at("translational"));
  for (const auto& b : j.at("bins"))
    w.bins.push_back({number_or_nan(b[0]), number_or_nan(b[1]), b[2].get<std::size_t>()});
  return w;
}

// The binary that ran one call of a point: what a result is traced back to.
struct Build {
  std::string version, git_revision;
  bool operator==(const Build&) const = default;
};

Build this_build() { return {project_version(), git_revision()}; }

// Every build that contributed to a point, in order, a resume by the same
// build not repeated.
nlohmann::json builds_json(const std::vector<Build>& builds) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t k = 0; k < builds.size(); ++k) {
    if (k > 0 && builds[k] == builds[k - 1]) continue;
    out.push_back({{"version", builds[k].version}, {"git_revision", builds[k].git_revision}});
  }
  return out;
}

// Everything of a point besides the ShearRun, for the checkpoint's sidecar.
struct PointRecord {
  std::uint64_t step = 0;
  double initial_q6 = 0.0, initial_translational = 0.0;
  double initial_overlap = 0.0;  // the packing's largest overlap (Packing::largest_overlap)
  std::vector<Window> windows;
  WindowAccumulator open;
  double wall_seconds = 0.0;          // over every call
  std::vector<std::string> segments;  // "kernel x threads" of each call, in order
  std::vector<Build> builds;          // the binary of each call, in order (one per segment)

  [[nodiscard]] nlohmann::json to_json(const std::string& id) const {
    nlohmann::json windows_json = nlohmann::json::array();
    for (const Window& w : windows) windows_json.push_back(shearbench::to_json(w));
    return {{"point", id},
            {"step", step},
            {"initial",
             {{"q6", initial_q6}, {"translational", initial_translational}, {"largest_overlap", initial_overlap}}},
            {"windows", windows_json},
            {"open_window",
             {{"start_step", open.start_step},
              {"sum", open.sum},
              {"sum_squares", open.sum_squares},
              {"snapshots", open.snapshots},
              {"particles", open.particles}}},
            {"wall_seconds", wall_seconds},
            {"segments", segments},
            {"builds", builds_of_calls()}};
  }
  [[nodiscard]] nlohmann::json builds_of_calls() const {
    nlohmann::json out = nlohmann::json::array();
    for (const Build& b : builds) out.push_back({{"version", b.version}, {"git_revision", b.git_revision}});
    return out;
  }
  static PointRecord from_json(const nlohmann::json& j) {
    PointRecord r;
    r.step = j.at("step").get<std::uint64_t>();
    r.initial_q6 = number_or_nan(j.at("initial").at("q6"));
    r.initial_translational = number_or_nan(j.at("initial").at("translational"));
    // Absent from the sidecars of points started before the random start
    // existed: those started from fcc, which has no overlap.
    r.initial_overlap =
        j.at("initial").contains("largest_overlap") ? number_or_nan(j.at("initial").at("largest_overlap")) : 0.0;
    for (const auto& w : j.at("windows")) r.windows.push_back(window_from_json(w));
    const auto& open = j.at("open_window");
    r.open.start_step = open.at("start_step").get<std::uint64_t>();
    r.open.sum = open.at("sum").get<std::vector<double>>();
    r.open.sum_squares = open.at("sum_squares").get<std::vector<double>>();
    r.open.snapshots = open.at("snapshots").get<std::vector<std::uint64_t>>();
    r.open.particles = open.at("particles").get<std::vector<std::uint64_t>>();
    r.wall_seconds = j.at("wall_seconds").get<double>();
    r.segments = j.at("segments").get<std::vector<std::string>>();
    // Sidecars written before builds were recorded: their calls' binaries are
    // not known, and are said to be so rather than left out.
    if (j.contains("builds")) {
      for (const auto& b : j.at("builds"))
        r.builds.push_back({b.at("version").get<std::string>(), b.at("git_revision").get<std::string>()});
    } else {
      r.builds.assign(r.segments.size(), Build{"unknown", "unknown"});
    }
    return r;
  }
};

std::string read_text(const std::filesystem::path& path) { return read_file_whole(path, "file"); }

// The sidecar whose step matches the checkpoint's: windows.json, or the previous
// one when a stop fell between writing windows.json and the checkpoint.
PointRecord load_record(const std::filesystem::path& folder, const std::string& id, std::uint64_t step) {
  for (const char* name : {"windows.json", "windows.prev.json"}) {
    const std::filesystem::path path = folder / name;
    if (!std::filesystem::exists(path)) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_text(path));
    } catch (const nlohmann::json::exception& error) {
      throw std::invalid_argument(fmt::format("'{}' is damaged: {}", path.string(), error.what()));
    }
    if (j.value("point", std::string()) != id) {
      throw std::invalid_argument(
          fmt::format("'{}' belongs to point {}, not {}", path.string(), j.value("point", std::string("?")), id));
    }
    if (j.at("step").get<std::uint64_t>() == step) return PointRecord::from_json(j);
  }
  throw std::invalid_argument(fmt::format(
      "'{}' holds a checkpoint at step {} but no windows record of that step (windows.json, windows.prev.json)",
      folder.string(), step));
}

double q6_cutoff(const ShearScene& scene) {
  // 1.2 x the nearest-neighbour distance of the fcc lattice the packing starts
  // from: the first shell of the crystal, and about the first minimum of g(r)
  // in a dense fluid.
  const double spacing = scene.box_side() / fcc_cells_for(scene.particles);
  return 1.2 * spacing / std::numbers::sqrt2;
}

void measure_order(const ShearScene& scene, const SystemState& state, std::uint64_t step, double& q6,
                   double& translational) {
  const LeesEdwardsBox box{scene.box_side(), scene.shear_rate};
  q6 = bond_orientational_order(state.position, box, box.offset(step, scene.dt), q6_cutoff(scene));
  translational = fcc_translational_order(state.position, box.side, fcc_cells_for(scene.particles));
}

std::size_t profile_bins(const ShearScene& scene) { return scene.profile_bins > 0 ? scene.profile_bins : 10; }

// ---- Analysis -------------------------------------------------------------

struct Component {
  const char* name;
  int row, column;
};
constexpr Component kComponents[] = {{"xx", 0, 0}, {"yy", 1, 1}, {"zz", 2, 2}, {"xz", 0, 2}};

nlohmann::json estimate_json(const std::vector<double>& values) {
  if (values.size() < 8) return nullptr;
  const SeriesEstimate e = estimate_mean(values);
  return {{"mean", e.mean},
          {"standard_error", e.standard_error},
          {"converged", e.converged},
          {"autocorrelation_time_samples", e.autocorrelation_time}};
}

nlohmann::json analyse(const RheologyPoint& point, const ShearRun& run, const PointRecord& record) {
  const ShearScene& scene = point.scene;
  const ShearResult result = run.result();
  const std::vector<StressSample>& samples = result.samples;
  const double side = scene.box_side();

  // Bands, window by window; the averages stop where one forms.
  std::vector<BandAnalysis> bands;
  nlohmann::json windows = nlohmann::json::array();
  for (const Window& w : record.windows) {
    BandAnalysis a;
    bool analysed = true;
    try {
      a = analyse_velocity_profile(w.bins, side, scene.shear_rate);
    } catch (const std::invalid_argument&) {
      analysed = false;  // fewer than 4 occupied bins
    }
    bands.push_back(a);
    windows.push_back({{"end_strain", static_cast<double>(w.end_step) * scene.dt * std::fabs(scene.shear_rate)},
                       {"q6", w.q6},
                       {"banded", analysed && a.banded},
                       {"nonlinearity", analysed ? nlohmann::json(a.nonlinearity) : nlohmann::json(nullptr)},
                       {"noise", analysed ? nlohmann::json(a.noise) : nlohmann::json(nullptr)},
                       {"half_shear_width", analysed ? nlohmann::json(a.half_shear_width) : nlohmann::json(nullptr)},
                       {"band_centre", analysed ? nlohmann::json(a.band_centre) : nlohmann::json(nullptr)}});
  }
  const std::optional<std::size_t> onset = band_onset(bands);
  const std::uint64_t end_step = onset ? record.windows[*onset].start_step : std::numeric_limits<std::uint64_t>::max();

  std::vector<double> shear_series;
  for (const StressSample& s : samples) shear_series.push_back((s.collisional + s.streaming)(0, 2));
  const std::size_t cut = shear_series.size() >= 20 ? steady_state_start(shear_series) : 0;
  std::vector<std::size_t> kept;
  for (std::size_t k = cut; k < samples.size(); ++k) {
    if (samples[k].step < end_step) kept.push_back(k);
  }
  const auto strain_of = [&](std::uint64_t step) {
    return static_cast<double>(step) * scene.dt * std::fabs(scene.shear_rate);
  };

  nlohmann::json stress = nlohmann::json::object();
  const auto series_of = [&](int part, int row, int column) {
    std::vector<double> v;
    for (const std::size_t k : kept) {
      const StressSample& s = samples[k];
      const Mat3 m = part == 0 ? Mat3(s.collisional + s.streaming) : part == 1 ? s.collisional : s.streaming;
      v.push_back(m(row, column));
    }
    return v;
  };
  const char* parts[] = {"total", "collisional", "streaming"};
  for (int part = 0; part < 3; ++part) {
    nlohmann::json components = nlohmann::json::object();
    for (const Component& c : kComponents) components[c.name] = estimate_json(series_of(part, c.row, c.column));
    stress[parts[part]] = components;
  }

  // Dimensionless forms (compression positive P / (rho_p d^2 gamma^2)) and C2.
  const double c2_factor = scene.effective_viscosity_factor();  // C2 = 2 a sigma_xz / (R gamma)
  const double density = scene.mass / (4.0 / 3.0 * std::numbers::pi * std::pow(scene.radius, 3));
  const double diameter = 2.0 * scene.radius;
  const double scale = density * diameter * diameter * scene.shear_rate * scene.shear_rate;
  nlohmann::json dimensionless = nullptr, viscosity = nullptr, anisotropy = nullptr;
  const nlohmann::json& total = stress["total"];
  if (!total["xz"].is_null()) {
    const double sxx = total["xx"]["mean"], syy = total["yy"]["mean"], szz = total["zz"]["mean"];
    const double sxz = total["xz"]["mean"], sxz_error = total["xz"]["standard_error"];
    const double pressure = -(sxx + syy + szz) / 3.0;
    const auto part_pressure = [&](const char* part) {
      const nlohmann::json& p = stress[part];
      return -(p["xx"]["mean"].get<double>() + p["yy"]["mean"].get<double>() + p["zz"]["mean"].get<double>()) / 3.0;
    };
    dimensionless = {{"P_xx", -sxx / scale},
                     {"P_yy", -syy / scale},
                     {"P_zz", -szz / scale},
                     {"pressure", pressure / scale},
                     {"shear_stress", sxz / scale},
                     {"shear_stress_standard_error", sxz_error / scale},
                     {"pressure_collisional", part_pressure("collisional") / scale},
                     {"pressure_streaming", part_pressure("streaming") / scale},
                     {"shear_stress_collisional", stress["collisional"]["xz"]["mean"].get<double>() / scale},
                     {"shear_stress_streaming", stress["streaming"]["xz"]["mean"].get<double>() / scale}};
    viscosity = {{"C2", c2_factor * sxz}, {"standard_error", std::fabs(c2_factor) * sxz_error}};
    anisotropy = {
        {"N1_over_p", (sxx - szz) / pressure}, {"N2_over_p", (szz - syy) / pressure}, {"stress_ratio", sxz / pressure}};
  }
  // C1..C4 of eq. 56 from the stress combinations that isolate each in simple
  // shear, each formed per sample so that its error bar carries the components'
  // correlations. S0 = (R/a) T_n gamma^2.
  const double time_unit_for_stress = scene.spring_time();
  const double s0 = scene.law.dashpot / scene.radius * time_unit_for_stress * scene.shear_rate * scene.shear_rate;
  const auto combination = [&](auto&& formula) {
    std::vector<double> v;
    for (const std::size_t k : kept) {
      const Mat3 m = samples[k].collisional + samples[k].streaming;
      v.push_back(formula(m));
    }
    return estimate_json(v);
  };
  const nlohmann::json constitutive = {
      {"C1", combination([&](const Mat3& m) { return (m(2, 2) - m(0, 0)) / s0; })},
      {"C2", combination([&](const Mat3& m) { return c2_factor * m(0, 2); })},
      {"C3", combination([&](const Mat3& m) { return 2.0 * (m(0, 0) + m(2, 2) - 2.0 * m(1, 1)) / s0; })},
      {"C4", combination([&](const Mat3& m) { return 2.0 * m(1, 1) / s0; })},
      {"relaxation_time_times_strain_rate", scene.relaxation_time() * std::fabs(scene.shear_rate)}};
  nlohmann::json order = {
      {"initial_state", to_string(scene.initial)},
      {"initial_largest_overlap", record.initial_overlap},
      {"q6_initial", record.initial_q6},
      {"translational_initial", record.initial_translational},
      {"q6_final", record.windows.empty() ? nlohmann::json(nullptr) : nlohmann::json(record.windows.back().q6)}};
  const double time_unit = scene.spring_time();
  return {
      {"point", point.id},
      {"provenance",
       {{"version", project_version()}, {"git_revision", git_revision()}, {"builds", builds_json(record.builds)}}},
      {"units", fmt::format("a = {}, m = {}, T_n = {}; stress in m/(a T_n^2), tension positive; P compression positive",
                            scene.radius, scene.mass, time_unit)},
      // Every field of the scene (scene_fields.hpp), then the point's own.
      {"parameters", point_parameters_json(point)},
      {"steady_state",
       {{"rule", "MSER-5 on sigma_xz; averages end at a shear band's onset"},
        {"from_strain", cut < samples.size() ? nlohmann::json(strain_of(samples[cut].step)) : nlohmann::json(nullptr)},
        {"to_strain", kept.empty() ? nlohmann::json(nullptr) : nlohmann::json(strain_of(samples[kept.back()].step))},
        {"samples", kept.size()}}},
      {"stress", stress},
      {"dimensionless", dimensionless},
      {"effective_viscosity", viscosity},
      {"anisotropy", anisotropy},
      {"constitutive", constitutive},
      {"band",
       {{"onset_strain",
         onset ? nlohmann::json(strain_of(record.windows[*onset].start_step)) : nlohmann::json(nullptr)},
        {"windows", windows}}},
      {"order", order},
      {"mean_contacts_per_particle", result.mean_contacts_per_particle},
      {"cost",
       {{"particle_steps", static_cast<double>(scene.particles) * static_cast<double>(scene.steps)},
        {"wall_seconds", record.wall_seconds},
        {"segments", record.segments}}},
  };
}

std::string profiles_csv(const PointRecord& record, const ShearScene& scene) {
  std::string csv = "end_strain,bin,z,velocity_x,standard_error,particle_samples\n";
  const double side = scene.box_side();
  for (const Window& w : record.windows) {
    const double strain = static_cast<double>(w.end_step) * scene.dt * std::fabs(scene.shear_rate);
    for (std::size_t b = 0; b < w.bins.size(); ++b) {
      const ProfileBin& bin = w.bins[b];
      const double z = (static_cast<double>(b) + 0.5) * side / static_cast<double>(w.bins.size());
      // Empty bins stay empty fields: no velocity was measured there.
      csv += bin.count == 0 ? fmt::format("{:.10g},{},{:.10g},,,0\n", strain, b, z)
                            : fmt::format("{:.10g},{},{:.10g},{:.10g},{:.10g},{}\n", strain, b, z, bin.velocity,
                                          bin.standard_error, bin.count);
    }
  }
  return csv;
}

std::string order_csv(const PointRecord& record, const ShearScene& scene) {
  std::string csv = fmt::format("strain,q6,fcc_translational_order\n0,{:.10g},{:.10g}\n", record.initial_q6,
                                record.initial_translational);
  for (const Window& w : record.windows) {
    csv += fmt::format("{:.10g},{:.10g},{:.10g}\n",
                       static_cast<double>(w.end_step) * scene.dt * std::fabs(scene.shear_rate), w.q6, w.translational);
  }
  return csv;
}

}  // namespace

nlohmann::json point_parameters_json(const RheologyPoint& point) {
  const ShearScene& scene = *point.scene;
  nlohmann::json parameters = scene_parameters_json(scene);
  parameters["restitution"] = point.restitution;
  parameters["ratio"] = scene.law.ratio(scene.mass);
  parameters["shear_rate_times_Tn"] = scene.shear_rate * scene.spring_time();
  parameters["strain"] = point.strain;
  parameters["box_side"] = scene.box_side();
  return parameters;
}

PointStatus rheology_point_status(const std::filesystem::path& folder, const RheologyPoint& point) {
  namespace fs = std::filesystem;
  const fs::path path = folder / "summary.json";
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (!fs::exists(status)) return {};
  const auto damaged = [&](const std::string& what) { return PointStatus{false, path.string() + " " + what, {}}; };
  if (!fs::is_regular_file(status)) return damaged("is not a file");
  nlohmann::json summary;
  try {
    std::ifstream in(path);
    summary = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    return damaged(fmt::format("does not parse as JSON ({})", e.what()));
  }
  if (!summary.is_object()) return damaged("is not a JSON object");
  if (!summary.contains("point") || summary["point"] != point.id) {
    return damaged(fmt::format("is not point {}'s (its \"point\" is {})", point.id,
                               summary.contains("point") ? summary["point"].dump() : "missing"));
  }
  // The objects the study's tables read (rheology_tables.cpp): each present,
  // an object or (where a point has no such result) null.
  for (const char* key : {"parameters", "stress", "steady_state", "dimensionless", "effective_viscosity", "anisotropy",
                          "band", "order", "constitutive", "cost"}) {
    if (!summary.contains(key)) return damaged(fmt::format("lacks \"{}\"", key));
    if (!summary[key].is_object() && !summary[key].is_null())
      return damaged(fmt::format("\"{}\" is not an object", key));
  }
  if (!summary["parameters"].is_object() || !summary["stress"].is_object()) {
    return damaged("has no parameters or stresses");
  }
  for (const char* part : {"total", "collisional", "streaming"}) {
    if (!summary["stress"].contains(part) || !summary["stress"][part].is_object()) {
      return damaged(fmt::format("lacks the {} stress", part));
    }
  }
  // The recorded scene against the study's. A key the summary lacks was not
  // recorded when the point ran (summaries written before the field existed)
  // and is not compared.
  const nlohmann::json& recorded = summary["parameters"];
  const nlohmann::json expected = point_parameters_json(point);
  std::string differences;
  for (const auto& [key, value] : expected.items()) {
    if (key == "threads" || !recorded.contains(key)) continue;
    const nlohmann::json& was = recorded[key];
    const bool same_kind = (was.is_number() && value.is_number()) || was.type() == value.type();
    if (!same_kind) {
      return damaged(fmt::format("records parameters.{} = {}, not a {}", key, was.dump(), value.type_name()));
    }
    // Numbers compared across JSON's integer and float kinds.
    if (was != value)
      differences += fmt::format("{}{} = {} (now {})", differences.empty() ? "" : ", ", key, was.dump(), value.dump());
  }
  if (!differences.empty()) {
    throw std::invalid_argument(
        fmt::format("point {}: {} records another scene than the study now gives: {}. Its results are of another "
                    "point: remove the folder {} to recompute it with the study's values, or restore the study file",
                    point.id, path.string(), differences, folder.string()));
  }
  return {true, {}, std::move(summary)};
}

namespace {

// A point's own part of its run: the profile and order windows, kept beside
// every checkpoint (windows.json), and its files and analysis once it is done.
class PointObserver final : public RunObserver {
 public:
  PointObserver(const RheologyPoint& point, std::filesystem::path folder, const std::function<void(double)>& progress)
      : point_(point),
        scene_(*point.scene),
        folder_(std::move(folder)),
        progress_(progress),
        started_(std::chrono::steady_clock::now()) {}

  void started(const SystemState& initial, double initial_overlap) override {
    record_.initial_overlap = initial_overlap;
    measure_order(scene_, initial, 0, record_.initial_q6, record_.initial_translational);
    record_.open.reset(profile_bins(scene_), 0);
    begin_call();
  }
  void resumed(const ShearRun& run) override {
    record_ = load_record(folder_, point_.id, run.step());
    begin_call();
  }
  [[nodiscard]] std::uint64_t next_pause(std::uint64_t step) const override {
    return std::min(scene_.steps, (step / point_.snapshot_every + 1) * point_.snapshot_every);
  }
  // A snapshot of the profile; at a window's end, the window's profile and
  // order, and a checkpoint.
  bool paused(const ShearRun& run) override {
    const SystemState state = run.state();
    record_.open.add(state, scene_.box_side());
    if (run.step() - record_.open.start_step < point_.window_steps && run.step() != scene_.steps) return false;
    Window w;
    w.start_step = record_.open.start_step;
    w.end_step = run.step();
    w.bins = record_.open.bins();
    measure_order(scene_, state, run.step(), w.q6, w.translational);
    record_.windows.push_back(std::move(w));
    record_.open.reset(profile_bins(scene_), run.step());
    if (progress_) progress_(static_cast<double>(run.step()) / static_cast<double>(scene_.steps));
    return true;
  }
  // The windows record of the checkpoint's step, written before it: the one
  // before stays as windows.prev.json until the checkpoint has replaced its own.
  void checkpointing(const ShearRun& run) override {
    account();
    record_.step = run.step();
    const std::filesystem::path current = folder_ / "windows.json";
    if (std::filesystem::exists(current)) std::filesystem::rename(current, folder_ / "windows.prev.json");
    write_file_atomically(current, record_.to_json(point_.id).dump());
  }
  void finished(const ShearRun& run, const nlohmann::json& summary) override {
    account();
    write_file_atomically(folder_ / "profiles.csv", profiles_csv(record_, scene_));
    write_file_atomically(folder_ / "order.csv", order_csv(record_, scene_));
    nlohmann::json point_summary = analyse(point_, run, record_);
    point_summary["run"] = summary;
    write_file_atomically(folder_ / "summary.json", point_summary.dump(2) + "\n");
  }

 private:
  void begin_call() {
    record_.segments.push_back(fmt::format("{} x {}", scene_.kernel, scene_.threads));
    record_.builds.push_back(this_build());
  }
  // This call's time so far into the record's total.
  void account() {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    record_.wall_seconds += seconds - accounted_;
    accounted_ = seconds;
  }

  const RheologyPoint& point_;
  const ShearScene& scene_;
  std::filesystem::path folder_;
  const std::function<void(double)>& progress_;
  std::chrono::steady_clock::time_point started_;
  double accounted_ = 0.0;
  PointRecord record_;
};

}  // namespace

PointRunInfo run_rheology_point(const RheologyPoint& point, const std::filesystem::path& folder,
                                const std::atomic<bool>* stop, const std::function<void(double)>& progress) {
  PointObserver observer(point, folder, progress);
  RunRequest request;
  request.out = folder;
  request.checkpoint = folder / "checkpoint.bin";
  request.checkpoint_every = 0;  // at the windows' ends (PointObserver::paused)
  request.progress = false;      // points run side by side
  request.command = "rheology";
  request.stop = stop;
  request.lock_output = false;    // the study's lock covers its points
  request.write_summary = false;  // the point's summary.json holds the run's
  const RunOutcome outcome = run_into_folder(point.scene, request, &observer);
  return {outcome.steps_taken, outcome.wall_seconds, outcome.status == RunStatus::finished};
}

}  // namespace shearbench
