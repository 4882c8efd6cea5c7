#include <shearbench/formats/scene_file.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <variant>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/io/read_file.hpp>
#include <shearbench/io/validate.hpp>
#include <shearbench/harness/scene_fields.hpp>

namespace shearbench {
namespace {

// Reads one TOML table with a fixed set of keys, with messages that name the
// file and the dotted key.
class TableReader {
 public:
  TableReader(const toml::table* table, std::string path, const std::string& origin)
      : table_(table), path_(std::move(path)), origin_(origin) {}

  [[nodiscard]] bool present() const { return table_ != nullptr; }
  [[nodiscard]] bool has(std::string_view key) const { return table_ && table_->contains(key); }

  void allow(std::initializer_list<std::string_view> keys) const {
    if (!table_) return;
    const std::set<std::string_view> allowed(keys);
    for (const auto& [key, node] : *table_) {
      if (!allowed.contains(key.str())) {
        std::string names;
        for (const auto k : keys) names += (names.empty() ? "" : ", ") + std::string(k);
        fail(fmt::format("unknown key '{}' (allowed here: {})", dotted(key.str()), names));
      }
    }
  }

  [[nodiscard]] std::optional<double> number(std::string_view key) const {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    if (auto v = node->value_exact<double>()) return *v;
    if (auto v = node->value_exact<std::int64_t>()) return static_cast<double>(*v);
    fail(fmt::format("{} = {} has the wrong type: expected a number", dotted(key), text_of(*node)));
  }

  [[nodiscard]] std::optional<std::int64_t> integer(std::string_view key) const {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    if (auto v = node->value_exact<std::int64_t>()) return *v;
    fail(fmt::format("{} = {} has the wrong type: expected an integer", dotted(key), text_of(*node)));
  }

  [[nodiscard]] std::optional<std::string> string(std::string_view key) const {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    if (auto v = node->value_exact<std::string>()) return *v;
    fail(fmt::format("{} = {} has the wrong type: expected a string", dotted(key), text_of(*node)));
  }

  [[nodiscard]] double required_number(std::string_view key) const {
    if (auto v = number(key)) return *v;
    fail(fmt::format("missing key '{}' (a number)", dotted(key)));
  }

  // Range checks reported with the dotted key.
  double positive(std::string_view key, double value) const {
    guard([&] { require_positive(dotted(key), value); });
    return value;
  }
  double in_range(std::string_view key, double value, double lo, double hi, bool lower_open = false,
                  bool upper_open = false) const {
    guard([&] { require_range(dotted(key), value, lo, hi, lower_open, upper_open); });
    return value;
  }
  std::int64_t at_least(std::string_view key, std::int64_t value, std::int64_t minimum) const {
    guard([&] { require_at_least(dotted(key), value, minimum); });
    return value;
  }
  // An integer in [lo, hi], checked before narrowing (threads = 4294967297 must not become 1).
  std::int64_t integer_in(std::string_view key, std::int64_t value, std::int64_t lo, std::int64_t hi) const {
    guard([&] { require_integer_range(dotted(key), value, lo, hi); });
    return value;
  }
  std::string one_of(std::string_view key, const std::string& value,
                     std::initializer_list<std::string_view> options) const {
    for (const auto option : options) {
      if (value == option) return value;
    }
    std::string names;
    for (const auto option : options) names += (names.empty() ? "" : ", ") + std::string(option);
    fail(fmt::format("{} = \"{}\" is not allowed: it must be one of {}", dotted(key), value, names));
  }

  // contact.scheme: one of the six contact schemes by name (contact_scheme.hpp);
  // a bad name is refused at its line and column, with the list.
  [[nodiscard]] std::optional<ContactScheme> contact_scheme(std::string_view key) const {
    const auto name = string(key);
    if (!name) return std::nullopt;
    try {
      return parse_contact_scheme(*name);
    } catch (const std::invalid_argument&) {
      const toml::source_region& where = find(key)->source();
      throw std::invalid_argument(fmt::format("{}:{}:{}: {} = \"{}\" is not allowed: it must be one of {}", origin_,
                                              where.begin.line, where.begin.column, dotted(key), *name,
                                              contact_scheme_names()));
    }
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(fmt::format("{}: {}", origin_, what));
  }
  [[nodiscard]] std::string dotted(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }

 private:
  template <class Check>
  void guard(Check&& check) const {
    try {
      check();
    } catch (const std::invalid_argument& error) {
      fail(error.what());
    }
  }
  [[nodiscard]] const toml::node* find(std::string_view key) const { return table_ ? table_->get(key) : nullptr; }
  static std::string text_of(const toml::node& node) {
    std::ostringstream out;
    node.visit([&](const auto& value) { out << value; });
    return out.str();
  }

  const toml::table* table_;
  std::string path_;
  const std::string& origin_;
};

const toml::table* subtable(const toml::table& root, std::string_view key, const std::string& origin) {
  const toml::node* node = root.get(key);
  if (!node) return nullptr;
  if (!node->is_table()) {
    throw std::invalid_argument(fmt::format("{}: '{}' has the wrong type: expected a table [{}]", origin, key, key));
  }
  return node->as_table();
}

struct Contact {
  ContactModel model = ContactModel::series;
  ContactScheme scheme = kPlainScheme;
  double stiffness = 1.0;
  double dashpot = 0.0;
  double contact_distance = 2.0;
};

Contact read_contact(const toml::table& root, double radius, double mass, const std::string& origin) {
  const TableReader t(subtable(root, "contact", origin), "contact", origin);
  if (!t.present()) t.fail("missing table [contact]");
  t.allow({"model", "scheme", "stiffness", "dashpot", "ratio", "restitution", "contact_distance", "coating"});
  Contact c;
  c.model = t.one_of("model", t.string("model").value_or("series"), {"series", "parallel"}) == "parallel"
                ? ContactModel::parallel
                : ContactModel::series;
  if (auto scheme = t.contact_scheme("scheme")) c.scheme = *scheme;
  c.stiffness = t.positive("stiffness", t.required_number("stiffness"));
  const int given = int{t.has("dashpot")} + int{t.has("ratio")} + int{t.has("restitution")};
  if (given != 1) {
    t.fail(
        fmt::format("give exactly one of contact.dashpot, contact.ratio (T_n/T_r) and contact.restitution; "
                    "{} given",
                    given));
  }
  // The one dimensionless group of a contact, T_n/T_r (ContactLaw::from_ratio).
  const auto dashpot_for = [&](double ratio) { return ContactLaw::from_ratio(c.stiffness, ratio, mass, 2.0).dashpot; };
  if (auto r = t.number("dashpot")) {
    c.dashpot = t.positive("dashpot", *r);
  } else if (auto ratio = t.number("ratio")) {
    t.in_range("ratio", *ratio, 0.0, 1e12, c.model == ContactModel::parallel);
    c.dashpot = dashpot_for(*ratio);
  } else {
    const double e = t.in_range("restitution", *t.number("restitution"), 0.0, 1.0, /*lower_open=*/true);
    if (e == 1.0 && c.model == ContactModel::parallel) t.fail("contact.restitution = 1 needs the series model");
    const double target = e == 1.0                          ? 0.0
                          : c.model == ContactModel::series ? reference::series_ratio_for_restitution(e)
                                                            : reference::parallel_ratio_for_restitution(e);
    c.dashpot = dashpot_for(target);
  }
  if (t.has("contact_distance") && t.has("coating"))
    t.fail("give at most one of contact.contact_distance and contact.coating");
  if (auto r0 = t.number("contact_distance")) {
    c.contact_distance = t.in_range("contact_distance", *r0, 2.0 * radius, 4.0 * radius);
  } else if (auto h = t.number("coating")) {
    c.contact_distance = 2.0 * radius + 2.0 * t.in_range("coating", *h, 0.0, radius);
  } else {
    c.contact_distance = 2.0 * radius;
  }
  return c;
}

void read_run(const toml::table& root, Scene& scene, const std::string& origin) {
  const TableReader t(subtable(root, "run", origin), "run", origin);
  t.allow({"seed", "output", "kernel", "threads", "precision", "skin"});
  if (auto seed = t.integer("seed")) scene.shear.seed = static_cast<std::uint64_t>(t.at_least("seed", *seed, 0));
  scene.output = t.string("output").value_or("runs/" + scene.name);
  if (scene.output.empty()) t.fail("run.output = \"\" is empty: it must name a folder (\".\" for the current folder)");
  if (auto kernel = t.string("kernel"); kernel && *kernel != "auto") scene.kernel = *kernel;
  if (auto threads = t.integer("threads"))
    scene.threads = static_cast<int>(t.integer_in("threads", *threads, 1, std::numeric_limits<int>::max()));
  if (auto precision = t.string("precision"))
    scene.precision = t.one_of("precision", *precision, {"double", "float", "auto"});
}

// The neighbour-list skin, run.skin, in units of the radius a; its default is
// ShearScene's default skin at ShearScene's default radius, so that scenes
// without the key run as before.
double read_skin_radii(const toml::table& root, const std::string& origin) {
  const TableReader t(subtable(root, "run", origin), "run", origin);
  const double fallback = ShearScene{}.skin / ShearScene{}.radius;
  return t.in_range("skin", t.number("skin").value_or(fallback), 0.0, 4.0);
}

// particles.initial: the packing the run starts from (packing.hpp). A bad
// value is reported at its line and column.
InitialState read_initial_state(const toml::table& table, const TableReader& particles, const std::string& origin) {
  const auto name = particles.string("initial");
  if (!name) return InitialState::fcc;
  if (const auto initial = initial_state_from_name(*name)) return *initial;
  const auto& where = table.get("initial")->source().begin;
  throw std::invalid_argument(
      fmt::format("{}:{}:{}: particles.initial = \"{}\" is not allowed: it must be one of fcc (the lattice, then "
                  "random trial moves), random (a disordered packing)",
                  origin, where.line, where.column, *name));
}

// A scene's name is the default output folder's last component, so it must be
// one safe path component.
bool is_safe_name(const std::string& name) {
  if (name.empty() || name.size() > 200 || name.front() == '.' || name.front() == '-') return false;
  for (const char c : name) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

Scene parse_scene(std::string_view text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& error) {
    throw std::invalid_argument(fmt::format("{}:{}:{}: not valid TOML: {}", origin, error.source().begin.line,
                                            error.source().begin.column, error.description()));
  }
  const TableReader top(&root, "", origin);
  top.allow({"name", "kind", "particles", "contact", "flow", "time", "sampling", "collision", "run"});
  Scene scene;
  scene.origin = origin;
  scene.source = std::string(text);
  const auto name = top.string("name");
  if (!name) top.fail("missing key 'name' (a string)");  // an empty one is refused by the rule below
  if (!is_safe_name(*name)) {
    top.fail(
        fmt::format("name = \"{}\" is not allowed: the name is the default output folder runs/NAME, so it must "
                    "be one path component of at most 200 letters, digits, '.', '_' and '-', not starting with "
                    "'.' or '-'",
                    *name));
  }
  scene.name = *name;
  const std::string kind = top.one_of("kind", top.string("kind").value_or("shear"), {"shear", "collision"});
  scene.kind = kind == "collision" ? SceneKind::collision : SceneKind::shear;
  read_run(root, scene, origin);

  const TableReader time(subtable(root, "time", origin), "time", origin);
  if (!time.present()) top.fail("missing table [time]");

  if (scene.kind == SceneKind::collision) {
    for (const char* table : {"flow", "sampling"}) {
      if (root.contains(table)) top.fail(fmt::format("table [{}] is not used by a collision scene", table));
    }
    const TableReader particles(subtable(root, "particles", origin), "particles", origin);
    particles.allow({"radius", "mass"});
    const double radius = particles.positive("radius", particles.number("radius").value_or(1.0));
    const double mass = particles.positive("mass", particles.number("mass").value_or(1.0));
    const Contact contact = read_contact(root, radius, mass, origin);
    if (contact.contact_distance != 2.0 * radius) top.fail("a collision scene has bare spheres: no contact.coating");
    time.allow({"dt", "duration"});
    const double spring_time = std::sqrt(mass / contact.stiffness);
    CollisionSetup& c = scene.collision;
    c.model = contact.model;
    c.scheme = contact.scheme;
    c.ratio = ContactLaw{contact.stiffness, contact.dashpot, 2.0 * radius}.ratio(mass);
    c.dt = time.positive("dt", time.required_number("dt")) / spring_time;
    if (auto duration = time.number("duration")) c.max_time = time.positive("duration", *duration) / spring_time;
    const TableReader collision(subtable(root, "collision", origin), "collision", origin);
    collision.allow({"phase"});
    if (auto phase = collision.number("phase"))
      c.phase = collision.in_range("phase", *phase, 0.0, 1.0, false, /*upper_open=*/true);
    c.skin = read_skin_radii(root, origin);  // the collision's units have a = 1
    if (scene.kernel) c.kernel = *scene.kernel;
    return scene;
  }

  if (root.contains("collision")) top.fail("table [collision] is only for kind = \"collision\"");
  ShearScene& s = scene.shear;
  const TableReader particles(subtable(root, "particles", origin), "particles", origin);
  if (!particles.present()) top.fail("missing table [particles]");
  particles.allow({"count", "volume_fraction", "radius", "mass", "packing_sweeps", "initial"});
  const auto count = particles.integer("count");
  if (!count) particles.fail("missing key 'particles.count' (an integer)");
  s.particles =
      static_cast<std::size_t>(particles.integer_in("count", *count, 2, static_cast<std::int64_t>(kMaxParticles)));
  s.volume_fraction = particles.required_number("volume_fraction");
  s.radius = particles.positive("radius", particles.number("radius").value_or(1.0));
  s.mass = particles.positive("mass", particles.number("mass").value_or(1.0));
  if (auto sweeps = particles.integer("packing_sweeps")) {
    s.packing_sweeps =
        static_cast<int>(particles.integer_in("packing_sweeps", *sweeps, 0, std::numeric_limits<int>::max()));
  }
  s.initial = read_initial_state(*subtable(root, "particles", origin), particles, origin);
  s.skin = read_skin_radii(root, origin) * s.radius;
  const Contact contact = read_contact(root, s.radius, s.mass, origin);
  s.model = contact.model;
  s.scheme = contact.scheme;
  s.law = {contact.stiffness, contact.dashpot, contact.contact_distance};

  const TableReader flow(subtable(root, "flow", origin), "flow", origin);
  flow.allow({"shear_rate"});
  s.shear_rate = flow.in_range("shear_rate", flow.number("shear_rate").value_or(0.0), -1e3, 1e3);

  time.allow({"dt", "steps", "warmup_steps"});
  s.dt = time.required_number("dt");
  const auto steps = time.integer("steps");
  if (!steps) time.fail("missing key 'time.steps' (an integer)");
  s.steps = static_cast<std::uint64_t>(time.at_least("steps", *steps, 1));
  if (auto warmup = time.integer("warmup_steps")) {
    s.warmup_steps = static_cast<std::uint64_t>(time.at_least("warmup_steps", *warmup, 0));
  }

  const TableReader sampling(subtable(root, "sampling", origin), "sampling", origin);
  sampling.allow({"stress_every", "profile_bins", "dump_every"});
  if (auto every = sampling.integer("stress_every")) {
    s.sample_every = static_cast<std::uint64_t>(sampling.at_least("stress_every", *every, 0));
  }
  if (auto every = sampling.integer("dump_every")) {
    scene.dump_every = static_cast<std::uint64_t>(
        sampling.in_range("dump_every", static_cast<double>(*every), 0, static_cast<double>(s.steps)));
  }
  if (auto bins = sampling.integer("profile_bins")) {
    s.profile_bins = static_cast<std::size_t>(sampling.in_range("profile_bins", static_cast<double>(*bins), 0, 10000));
  }
  if (scene.kernel) s.kernel = *scene.kernel;
  if (scene.threads) s.threads = *scene.threads;
  // The values are checked by checked_shear_scene, once the kernel and threads
  // are planned.
  return scene;
}

CheckedShearScene checked_shear_scene(const Scene& scene) {
  if (scene.kind != SceneKind::shear) {
    throw std::invalid_argument(fmt::format("{}: not a shear scene (kind = \"collision\")", scene.origin));
  }
  try {
    return validate(scene.shear);
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument(fmt::format("{}: {}", scene.origin, error.what()));
  }
}

Scene load_scene(const std::filesystem::path& path) {
  return parse_scene(read_file_whole(path, "scene file"), path.string());
}

namespace {

// A value as TOML writes it: a double with a point or an exponent (so that it
// reads back as a float), shortest round-trip; a string quoted.
std::string toml_text(const SceneFileEntry& entry) {
  return std::visit(
      [&](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) {
          if (std::isnan(v)) return "nan";
          if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
          std::string text = fmt::format("{}", v);
          if (text.find_first_of(".e") == std::string::npos) text += ".0";
          return text;
        } else if constexpr (std::is_same_v<T, std::uint64_t>) {
          if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
            throw std::invalid_argument(
                fmt::format("{}.{} = {} cannot be written to a scene file: TOML's integers "
                            "end at 2^63 - 1",
                            entry.table, entry.key, v));
          }
          return fmt::format("{}", v);
        } else if constexpr (std::is_same_v<T, bool>) {
          return v ? "true" : "false";
        } else {
          std::string quoted = "\"";
          for (const char c : v) {
            if (c == '"' || c == '\\') quoted += '\\';
            quoted += c;
          }
          return quoted + "\"";
        }
      },
      entry.value);
}

}  // namespace

std::string shear_scene_file(const ShearScene& scene, std::string_view name, std::uint64_t dump_every) {
  std::vector<SceneFileEntry> entries;
  for (const SceneField& field : scene_fields()) {
    if (auto entry = scene_file_entry(field, scene)) entries.push_back(*entry);
  }
  if (dump_every > 0) entries.push_back({"sampling", "dump_every", dump_every});
  std::string text = fmt::format("name = \"{}\"\nkind = \"shear\"\n", name);
  // Tables in the order of their first field, each field under its table.
  std::vector<std::string_view> tables;
  for (const SceneFileEntry& e : entries) {
    if (std::find(tables.begin(), tables.end(), e.table) == tables.end()) tables.push_back(e.table);
  }
  for (const std::string_view table : tables) {
    text += fmt::format("\n[{}]\n", table);
    for (const SceneFileEntry& e : entries) {
      if (e.table == table) text += fmt::format("{} = {}\n", e.key, toml_text(e));
    }
  }
  return text;
}

}  // namespace shearbench
