#pragma once
// How the series contact law is integrated over a step: the named schemes of
// the speed-versus-accuracy study. Two independent choices (derived in
// reference/PHYSICS.md section 5):
//
// ForceUpdate: how f advances over a step with the approach s held at a
//   constant rate s/dt, h = dt/T_r (reference/PHYSICS.md section 2.1):
//   - euler:       f' = f (1 - h) + K s (first order, unstable for h > 2);
//   - exponential: f' = f e^{-h} + K s (1 - e^{-h})/h (exact for a constant rate;
//                  stable for any h). Same instruction stream, other coefficients.
//
// ContactEvents: what happens in the steps where a contact starts and ends,
//   where the kick's midpoint rule is not second order (f rises from 0 with a
//   kink at first touch; the series force jumps to 0 at release):
//   - step:      a new contact counts its whole step's approach (history from
//                the step boundary, as in most DEM codes): first order;
//   - touch:     a new contact counts only the approach after first touch (the
//                plain scheme); e is first order in dt, T_c second order;
//   - corrected: touch, plus impulse corrections at first touch and at release
//                that make both events second order (reference/PHYSICS.md
//                sections 5.1 and 5.2; start_correction and release_correction
//                in pair_update.hpp).
//
// Units: see units.hpp.

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

namespace shearbench {

enum class ForceUpdate { euler, exponential };
enum class ContactEvents { step, touch, corrected };

struct ContactScheme {
  ForceUpdate update = ForceUpdate::exponential;
  ContactEvents events = ContactEvents::touch;

  friend constexpr bool operator==(const ContactScheme&, const ContactScheme&) = default;
};

struct NamedScheme {
  std::string_view name;
  ContactScheme scheme;
  std::string_view summary;
};

// Every scheme, the plain one (the default) first.
inline constexpr std::array<NamedScheme, 6> kContactSchemes{{
    {"exp-touch",
     {ForceUpdate::exponential, ContactEvents::touch},
     "exact exponential update, new contacts from first touch (plain, default)"},
    {"exp-event",
     {ForceUpdate::exponential, ContactEvents::corrected},
     "exact exponential update, start and release corrected for the fraction of the step in contact"},
    {"exp-step",
     {ForceUpdate::exponential, ContactEvents::step},
     "exact exponential update, history started at the step boundary"},
    {"euler-touch",
     {ForceUpdate::euler, ContactEvents::touch},
     "explicit Euler on df/dt (needs dt <= 2 T_r), new contacts from first touch"},
    {"euler-event",
     {ForceUpdate::euler, ContactEvents::corrected},
     "explicit Euler on df/dt (needs dt <= 2 T_r), start and release corrected"},
    {"euler-step",
     {ForceUpdate::euler, ContactEvents::step},
     "explicit Euler on df/dt (needs dt <= 2 T_r), history started at the step boundary"},
}};

inline constexpr ContactScheme kPlainScheme{};

[[nodiscard]] inline std::string contact_scheme_names() {
  std::string names;
  for (const NamedScheme& s : kContactSchemes) {
    if (!names.empty()) names += ", ";
    names += s.name;
  }
  return names;
}

[[nodiscard]] inline std::string_view to_string(const ContactScheme& scheme) {
  for (const NamedScheme& s : kContactSchemes) {
    if (s.scheme == scheme) return s.name;
  }
  return "unknown";
}

// Throws std::invalid_argument naming the value and listing the schemes.
[[nodiscard]] inline ContactScheme parse_contact_scheme(std::string_view name) {
  for (const NamedScheme& s : kContactSchemes) {
    if (s.name == name) return s.scheme;
  }
  throw std::invalid_argument("scheme = '" + std::string(name) + "' is unknown: choose one of " +
                              contact_scheme_names());
}

}  // namespace shearbench
