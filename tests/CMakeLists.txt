include(GoogleTest)

# Unit tests: every tests/unit/<area>/test_*.cpp is one executable linked against the
# library of its area (core -> fsi_core, fluid -> fsi_fluid, solid -> fsi_solid,
# coupling -> fsi_coupling). CTest label: unit.
function(fsi_add_gtest name sources libraries label)
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${libraries} GTest::gtest GTest::gtest_main fsi_project_options)
  target_compile_definitions(${name} PRIVATE FSI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit) # test_vectors.hpp
  gtest_discover_tests(${name} PROPERTIES LABELS "${label}" DISCOVERY_TIMEOUT 120)
endfunction()

# Unit tests of coupler/ (linked with fsi_coupler by tests/coupling.cmake); coupler/ is
# two-dimensional and not built in 3D.
set(FSI_COUPLER_UNIT_TESTS coupling_test_coupler_settings coupling_test_interface_residual)
foreach(area core fluid solid coupling)
  if(area STREQUAL "core")
    set(lib fsi_snapshots) # fsi_core and its HDF5 snapshot writer
  else()
    set(lib fsi_${area})
  endif()
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${area}/test_*.cpp)
  if(tests AND TARGET ${lib})
    foreach(test_source ${tests})
      get_filename_component(test_name ${test_source} NAME_WE)
      if(NOT TARGET fsi_coupler AND ${area}_${test_name} IN_LIST FSI_COUPLER_UNIT_TESTS)
        continue()
      endif()
      fsi_add_gtest(${area}_${test_name} ${test_source} ${lib} unit)
    endforeach()
  endif()
endforeach()

# The vector kernels' test reads the fluid library's private kernel header.
if(TARGET fluid_test_simd_kernels)
  target_include_directories(fluid_test_simd_kernels PRIVATE ${PROJECT_SOURCE_DIR}/fluid_solver/src)
endif()

# Integration, verification and validation tests are registered by each area's own file
# (tests/<area>.cmake), so that parts of the project can be worked on independently.
# Labels: integration (real processes), verification (analytic/convergence, bounded time),
# slow (validation runs; excluded from the default test command).
# A 3D build (FSI_DIM = 3, preset release-3d) registers the unit tests above and the 3D
# verification runs (tests/dim3.cmake, label dim3) only: the other areas' runs are 2D scenes,
# and the coupler and the conformance kit are not built in 3D.
if(FSI_DIM EQUAL 2)
  set(FSI_TEST_AREAS core fluid solid coupling fsi stability fem conformance checkpoint network programs fuzz cases)
else()
  set(FSI_TEST_AREAS coupling dim3)
endif()
foreach(area ${FSI_TEST_AREAS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${area}.cmake)
  endif()
endforeach()
