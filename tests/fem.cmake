# Tests of the finite-element solid (fem_solid/, docs/fem_solid.md). Registered only where
# fem_solid is built (deal.II found).
#   unit:         tests/unit/fem/test_*.cpp (GoogleTest, linked against fsi_fem), and the check
#                 that the program loads a single HDF5 library
#   verification: tests/unit/fem/verify_*.cpp (convergence against closed forms, seconds)
#   slow:         the large-deflection beam under gravity at three resolutions
if(NOT TARGET fsi_fem)
  return()
endif()

file(GLOB fem_unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/fem/test_*.cpp)
foreach(test_source ${fem_unit_tests})
  get_filename_component(test_name ${test_source} NAME_WE)
  fsi_add_gtest(fem_${test_name} ${test_source} fsi_fem unit)
endforeach()
file(GLOB fem_verification_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/fem/verify_*.cpp)
foreach(test_source ${fem_verification_tests})
  get_filename_component(test_name ${test_source} NAME_WE)
  fsi_add_gtest(fem_${test_name} ${test_source} fsi_fem verification)
endforeach()

# deal.II links the OpenMPI HDF5; a second (serial) HDF5 in the same process would corrupt
# both. ldd lists every shared library the program loads.
add_test(NAME fem_solid_loads_one_hdf5
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:fem_solid>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/unit/fem/check_one_hdf5.cmake)
set_tests_properties(fem_solid_loads_one_hdf5 PROPERTIES LABELS unit)

# The program on its shipped cases: exit codes, outputs.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME fem_solid_program
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/unit/fem/program_checks.py
          $<TARGET_FILE:fem_solid> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/fem_program)
set_tests_properties(fem_solid_program PROPERTIES LABELS unit TIMEOUT 120)

add_test(NAME fem_beam_gravity_convergence
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/fem_solid/scripts/beam_gravity_study.py
          --program $<TARGET_FILE:fem_solid> --case ${PROJECT_SOURCE_DIR}/cases/beam_gravity_stvk_fem.toml
          --output ${CMAKE_CURRENT_BINARY_DIR}/fem_beam_gravity --check)
set_tests_properties(fem_beam_gravity_convergence PROPERTIES LABELS slow TIMEOUT 1800)
