cmake_minimum_required(VERSION 3.25)
project(shearbench VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Benchmark suite for dense granular shear flow (Zhang & Rauenzahn 1997 series contact model)")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SHEARBENCH_NATIVE "Tune for the build machine (-march=native)" ON)
option(SHEARBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SHEARBENCH_TSAN "Build with ThreadSanitizer" OFF)
option(SHEARBENCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SHEARBENCH_WERROR "Treat compiler warnings in the project's own code as errors (CI)" OFF)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)

# Project-wide warnings and tuning, applied through one interface target so that
# third-party code is not affected.
add_library(shearbench_options INTERFACE)
target_compile_options(shearbench_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(SHEARBENCH_WERROR)
  target_compile_options(shearbench_options INTERFACE -Werror)
endif()
if(SHEARBENCH_NATIVE AND CMAKE_BUILD_TYPE STREQUAL "Release")
  target_compile_options(shearbench_options INTERFACE -march=native)
endif()
if(SHEARBENCH_SANITIZE)
  target_compile_options(shearbench_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(shearbench_options INTERFACE -fsanitize=address,undefined)
endif()
if(SHEARBENCH_TSAN)
  # With clang and LLVM's OpenMP runtime (CMake preset tsan, scripts/tsan.sh),
  # whose Archer tool tells ThreadSanitizer what OpenMP synchronises; GCC's
  # libgomp cannot. The GCC optimize pragmas of some kernels are GCC's own, which
  # clang ignores.
  target_compile_options(shearbench_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer -Wno-unknown-pragmas)
  target_link_options(shearbench_options INTERFACE -fsanitize=thread)
endif()

add_subdirectory(reference)
add_subdirectory(kernels)
add_subdirectory(suite)

# Optional: shearbench-lammps (suite/lammps), built when Debian's LAMMPS is there
# (packages lammps liblammps-dev, which scripts/setup.sh installs).
option(SHEARBENCH_LAMMPS "Build the LAMMPS driver shearbench-lammps when LAMMPS is found" ON)
if(SHEARBENCH_LAMMPS)
  find_package(LAMMPS QUIET CONFIG)
  if(LAMMPS_FOUND)
    message(STATUS "shearbench: LAMMPS ${LAMMPS_VERSION} found: building shearbench-lammps and its tests")
    add_subdirectory(suite/lammps)
  else()
    message(STATUS "shearbench: LAMMPS not found (apt-get install lammps liblammps-dev): "
                   "shearbench-lammps and its tests are not built")
  endif()
endif()

if(SHEARBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
