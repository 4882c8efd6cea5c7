#pragma once
// Checks that the LAMMPS library at run time is the one these sources were
// compiled against, and registers shearbench's styles with a LAMMPS instance.

#include <string>

namespace LAMMPS_NS {
class LAMMPS;
}

namespace shearbench::lammps {

// Empty when the library matches the headers (version, integer sizes);
// otherwise what differs. Uses only the C library interface, so that it is safe
// to call even when the class layouts disagree.
[[nodiscard]] std::string library_mismatch(void* handle);

// Adds pair style gran/series and fixes gran/series/history and
// deform/step-ahead to the instance's style maps. A deck's `clear` rebuilds those maps and forgets them.
void register_styles(LAMMPS_NS::LAMMPS* lmp);

}  // namespace shearbench::lammps
