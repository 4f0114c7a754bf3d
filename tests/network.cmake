# Coupled runs over a virtual network (label integration;network): coupler, fluid and solid each
# in its own network namespace joined by a bridge, over CURVE; resets, a link taken down, bad
# input, a delaying relay. Driver tests/integration/network/network_runs.py, one scenario per
# test; docs/network.md. Needs root and `ip netns`: otherwise each test prints
# "SKIPPED: <reason>" and is reported as skipped (exit code 77).
#   ctest --test-dir build/release -L network            all of them
#   ctest --test-dir build/release -L network -LE slow   the default set
set(FSI_NETWORK_DRIVER ${CMAKE_CURRENT_SOURCE_DIR}/integration/network/network_runs.py)
set(FSI_NETWORK_SCENARIOS curve_bit_identical refused_keys bad_input reset reset_plate link_lost
  delay_1ms)
# Longer runs through the 10 ms relay (about 2 x 10 ms per message round trip).
set(FSI_NETWORK_SLOW_SCENARIOS delay_10ms delay_10ms_plate)
foreach(scenario ${FSI_NETWORK_SCENARIOS} ${FSI_NETWORK_SLOW_SCENARIOS})
  add_test(NAME network_${scenario}
    COMMAND /usr/bin/python3 ${FSI_NETWORK_DRIVER} ${scenario}
      --build-dir ${PROJECT_BINARY_DIR}
      --source-dir ${PROJECT_SOURCE_DIR}
      --work-dir ${CMAKE_CURRENT_BINARY_DIR}/network_runs/${scenario})
  if(scenario IN_LIST FSI_NETWORK_SLOW_SCENARIOS)
    set(labels "integration;network;slow")
    set(limit 300)
  else()
    set(labels "integration;network")
    set(limit 150)
  endif()
  # RUN_SERIAL: the scenarios measure nothing, but each runs three processes on a small machine
  # and the reset scenarios depend on the run still being in progress when they break it.
  set_tests_properties(network_${scenario} PROPERTIES
    LABELS "${labels}" TIMEOUT ${limit} SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
    REQUIRED_FILES "${PROJECT_BINARY_DIR}/coupler/coupler;${PROJECT_BINARY_DIR}/coupler/fake_fluid;${PROJECT_BINARY_DIR}/coupler/fake_solid;${PROJECT_BINARY_DIR}/fluid_solver/fluid_solver;${PROJECT_BINARY_DIR}/solid_solver/solid_solver")
endforeach()
