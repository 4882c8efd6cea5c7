# shearbench-lammps: LAMMPS (Debian's liblammps, found by the top-level
# CMakeLists) with shearbench's contact styles. Only these translation units see
# the LAMMPS headers, and they see compat/fmt/format.h instead of Debian's fmt
# (see that header); nothing here links fmt.

add_executable(shearbench-lammps
  driver.cpp
  styles.cpp
  series_pair.cpp
  contact_history_fix.cpp
  step_ahead_fix.cpp
)
target_include_directories(shearbench-lammps BEFORE PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/compat)
target_link_libraries(shearbench-lammps PRIVATE LAMMPS::lammps shearbench_physics shearbench_options)
# The headers' version, checked against the library at start-up.
target_compile_definitions(shearbench-lammps PRIVATE SHEARBENCH_LAMMPS_HEADER_VERSION=${LAMMPS_VERSION})
