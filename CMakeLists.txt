cmake_minimum_required(VERSION 3.25)
project(fsi_ulph_nosbpd VERSION 0.1.0 LANGUAGES C CXX)

# Partitioned ULPH (fluid) - NOSB-PD (solid) fluid-structure interaction.
# Every dependency comes from Debian's packages (see scripts/install_deps.sh).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(FSI_DIM 2 CACHE STRING "Spatial dimension of the particle code (compile-time; 2 is validated, 3 builds the particle codes: preset release-3d)")
set_property(CACHE FSI_DIM PROPERTY STRINGS 2 3)
option(FSI_BUILD_TESTS "Build the test suite" ON)
option(FSI_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(FSI_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FSI_BUILD_FEM "Build the finite-element solid fem_solid (needs deal.II, Debian libdeal.ii-dev)" ON)
option(FSI_BUILD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; the fuzz preset, scripts/fuzz.sh)" OFF)
option(FSI_NATIVE "Optimise for this machine's CPU (-march=native: AVX2/AVX-512 where present); the binaries may not run on another CPU" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(toml11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Protobuf REQUIRED)
find_package(cppzmq REQUIRED)
find_package(Threads REQUIRED)
if(FSI_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()
if(FSI_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# Warnings and common flags for project code only (not generated protobuf code).
add_library(fsi_project_options INTERFACE)
target_compile_options(fsi_project_options INTERFACE -Wall -Wextra -Werror)
target_compile_definitions(fsi_project_options INTERFACE FSI_DIM=${FSI_DIM})
if(FSI_SANITIZE)
  # GCC 12 reports false "may be used uninitialized" warnings inside libstdc++ (std::regex,
  # std::function) when the sanitizers' instrumentation is on; they are not project bugs.
  target_compile_options(fsi_project_options INTERFACE -Wno-maybe-uninitialized)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FSI_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FSI_BUILD_FUZZ needs clang (libFuzzer): cmake --preset fuzz uses clang-14")
  endif()
  # Every target: the fuzzer's coverage and the sanitizers reach into the libraries fuzzed.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FSI_NATIVE)
  # Every target, so that Eigen's vector widths and alignment agree across object files.
  add_compile_options(-march=native)
  # GCC 12 reports false "may be used uninitialized" warnings inside Eigen's AVX-512 packet
  # code (predux of 8-double packets); they are not project bugs.
  target_compile_options(fsi_project_options INTERFACE -Wno-maybe-uninitialized)
endif()

add_subdirectory(core)
add_subdirectory(proto)
add_subdirectory(coupling)
add_subdirectory(fluid_solver)
add_subdirectory(solid_solver)
add_subdirectory(adapters)
# The coupler's fake participants (a free rigid body rotating in the plane) and the
# conformance kit (its body geometry and motions) are two-dimensional by construction: a 3D
# build has the particle codes, their adapters and the coupling library only.
if(FSI_DIM EQUAL 2)
  add_subdirectory(coupler)
  add_subdirectory(conformance)
else()
  message(STATUS "FSI_DIM = ${FSI_DIM}: coupler/ and conformance/ are two-dimensional, not built")
endif()
# The finite-element solid (deal.II, Debian libdeal.ii-dev): built where deal.II is found.
if(FSI_BUILD_FEM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fem_solid/CMakeLists.txt)
  find_package(deal.II 9.4 QUIET HINTS ${DEAL_II_DIR} /usr/share/cmake/deal.II)
  if(deal.II_FOUND)
    add_subdirectory(fem_solid)
  else()
    message(WARNING "deal.II 9.4 not found (Debian libdeal.ii-dev; ./fsi setup installs it): "
                    "fem_solid is not built")
  endif()
endif()
# The programs: thin mains over the libraries and adapters above (programs/CMakeLists.txt).
add_subdirectory(programs)
if(FSI_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(FSI_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(FSI_BUILD_BENCH)
  add_subdirectory(bench)
endif()
