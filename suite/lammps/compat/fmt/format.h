#pragma once
// Stand-in for <fmt/format.h>, seen only by the translation units that include
// LAMMPS headers (it comes first on their include path).
//
// Debian's LAMMPS headers (pointers.h, utils.h, error.h) include fmt/format.h and
// use fmt::make_args_checked, which exists only in the fmt v7 that LAMMPS bundles
// inside liblammps.so (namespace fmt::v7_lmp), not in Debian's libfmt-dev 9. Those
// headers need the names below only for declarations and for the formatting
// templates Error::all<S, Args...>, Error::one<...>, utils::logmesg<...>, which this
// code never instantiates: it passes plain std::string messages, which select the
// non-template overloads compiled into liblammps. An accidental call of a template
// (e.g. error->all(FLERR, "literal")) fails to compile with the message below
// instead of linking against symbols built with another fmt.

namespace fmt {

class string_view;  // declared only: used as a parameter type of functions never called here
class format_args;

template <typename...>
inline constexpr bool shearbench_fmt_stand_in = false;

template <typename... Args, typename S, typename... T>
void make_args_checked(const S&, const T&...) {
  static_assert(shearbench_fmt_stand_in<S, T...>,
                "LAMMPS formatting templates are unavailable in shearbench-lammps: pass a std::string "
                "(e.g. error->all(FLERR, std::string(...))) so that the non-template overload is used");
}

}  // namespace fmt
