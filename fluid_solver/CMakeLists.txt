# fsi_fluid: the ULPH fluid solver library (its program fluid_solver: programs/).
file(GLOB FSI_FLUID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_fluid STATIC ${FSI_FLUID_SOURCES})
target_include_directories(fsi_fluid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_fluid PUBLIC fsi_core fsi_snapshots fsi_project_options)

# The run-time selected vector kernels (simd_kernels.cpp, core/simd_level.hpp): no contraction
# into fused multiply-adds in their AVX2 / AVX-512 versions, so that they give the bits of the
# SSE2 version (GCC contracts by default in C++ whenever FMA is available).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/simd_kernels.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
