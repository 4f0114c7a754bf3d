# Checkpoint and restart of coupled runs (label integration; docs/coupling.md "Checkpoint and
# restart"): the plate scene to t = 0.02 s (50 windows, a checkpoint every 10) run
# uninterrupted, then killed (kill -9 of the fluid, the solid, the coupler: one run each, at a
# window drawn from a fixed seed) and restarted; every output must be bit-identical. The
# reference run is a fixture the kill runs share. About 10 s per run on one core.
set(FSI_CHECKPOINT_DRIVER ${CMAKE_CURRENT_SOURCE_DIR}/integration/checkpoint/checkpoint_runs.py)
set(FSI_CHECKPOINT_WORK ${CMAKE_CURRENT_BINARY_DIR}/checkpoint_runs)
foreach(scenario reference kill_fluid kill_solid kill_coupler restart_errors)
  add_test(NAME checkpoint_${scenario}
    COMMAND /usr/bin/python3 ${FSI_CHECKPOINT_DRIVER} ${scenario}
      --build-dir ${PROJECT_BINARY_DIR}
      --source-dir ${PROJECT_SOURCE_DIR}
      --work-dir ${FSI_CHECKPOINT_WORK}/${scenario}
      --reference-dir ${FSI_CHECKPOINT_WORK}/reference/run)
  set_tests_properties(checkpoint_${scenario} PROPERTIES
    LABELS integration TIMEOUT 300
    REQUIRED_FILES "${PROJECT_BINARY_DIR}/coupler/coupler;${PROJECT_BINARY_DIR}/fluid_solver/fluid_solver;${PROJECT_BINARY_DIR}/solid_solver/solid_solver")
  if(scenario STREQUAL "reference")
    set_tests_properties(checkpoint_${scenario} PROPERTIES FIXTURES_SETUP checkpoint_plate)
  else()
    set_tests_properties(checkpoint_${scenario} PROPERTIES FIXTURES_REQUIRED checkpoint_plate)
  endif()
endforeach()
