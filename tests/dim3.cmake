# Verification runs of a 3D build (FSI_DIM = 3, preset release-3d; label dim3): registered by
# tests/CMakeLists.txt in a 3D build only, next to the unit tests.
if(TARGET fluid_solver)
  set(_dim3_out ${CMAKE_BINARY_DIR}/fluid_runs)

  # cases/3d/hydrostatic_tank.toml, the 3D twin of fluid_hydrostatic_tank (tests/fluid.cmake)
  # with the same check and limits: still water for 2 s, bottom pressure within 2 % of rho g H,
  # peak speed after 0.5 s < 1 % of sqrt(g H), no particle beyond a wall face, no wall-guard
  # event. dx = H / 12 in a 0.2 x 0.2 m tank (1728 fluid particles, 5184 wall ghosts; 290 s
  # of CPU).
  add_test(NAME fluid_hydrostatic_tank_3d
    COMMAND sh -c "$<TARGET_FILE:fluid_solver> --case ${PROJECT_SOURCE_DIR}/cases/3d/hydrostatic_tank.toml --output ${_dim3_out}/hydrostatic_3d --force --quiet && /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/fluid_validation.py hydrostatic ${_dim3_out}/hydrostatic_3d --check")
  # OMP_WAIT_POLICY=passive: threads waiting at a barrier sleep instead of spinning. On a busy
  # machine (other tests of ctest -j, other builds) a spinning thread whose partner is
  # descheduled burns its core: a 0.05 s run took 62 s wall spinning, 16 s passive, 14 s on one
  # thread. The results do not depend on it.
  set_tests_properties(fluid_hydrostatic_tank_3d PROPERTIES LABELS "dim3;verification" TIMEOUT 1800
    ENVIRONMENT "OMP_WAIT_POLICY=passive")
endif()
