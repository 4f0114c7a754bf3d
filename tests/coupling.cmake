# Integration tests of the coupling (label integration): coupler + fake participants started
# by scripts/run_case.py, exactly as a user's run. Each scenario takes a few seconds.
set(FSI_COUPLING_DRIVER ${CMAKE_CURRENT_SOURCE_DIR}/integration/coupling/coupling_runs.py)
set(FSI_COUPLING_SCENARIOS
  serial parallel version_mismatch version_one dimension_mismatch participant_failure oversized_message energy_check
  silent_fluid silent_solid silent_coupler kill_coupler kill_fluid kill_solid sigint
  coupler_lost_by_hand long_ipc_path
  run_script_errors)
if(TARGET coupler) # a 3D build has no coupler
  foreach(scenario ${FSI_COUPLING_SCENARIOS})
    add_test(NAME coupling_integration_${scenario}
      COMMAND /usr/bin/python3 ${FSI_COUPLING_DRIVER} ${scenario}
        --build-dir ${PROJECT_BINARY_DIR}
        --source-dir ${PROJECT_SOURCE_DIR}
        --work-dir ${CMAKE_CURRENT_BINARY_DIR}/coupling_runs/${scenario})
    set_tests_properties(coupling_integration_${scenario} PROPERTIES
      LABELS integration TIMEOUT 90
      REQUIRED_FILES "${PROJECT_BINARY_DIR}/coupler/coupler;${PROJECT_BINARY_DIR}/fluid_solver/fluid_solver;${PROJECT_BINARY_DIR}/coupler/fake_fluid;${PROJECT_BINARY_DIR}/coupler/fake_solid")
  endforeach()
endif()

# Unit tests of the coupler library (the generic rule links fsi_coupling only).
foreach(test ${FSI_COUPLER_UNIT_TESTS})
  if(TARGET ${test})
    target_link_libraries(${test} PRIVATE fsi_coupler)
  endif()
endforeach()
# The coupled loop against a scripted coupler: the test plays the ROUTER side itself.
if(TARGET coupling_test_coupled_run)
  target_link_libraries(coupling_test_coupled_run PRIVATE cppzmq Threads::Threads)
endif()
# The ipc:// path limit of the up-front check against ZeroMQ's own bind.
if(TARGET coupling_test_ipc_path_limit)
  target_link_libraries(coupling_test_ipc_path_limit PRIVATE cppzmq)
endif()

# fsi_coupling links nothing of the project but fsi_base (standard library, Eigen headers), so
# that an outside solid links it without the core (docs/coupling.md §7). The coupling unit tests
# above link fsi_coupling alone, which checks the symbols; this checks the declared links.
get_target_property(FSI_COUPLING_LINKS fsi_coupling LINK_LIBRARIES)
foreach(lib fsi_core fsi_snapshots fsi_fluid fsi_solid fsi_coupler)
  if(lib IN_LIST FSI_COUPLING_LINKS)
    message(FATAL_ERROR "fsi_coupling must not link ${lib} (it links: ${FSI_COUPLING_LINKS})")
  endif()
endforeach()
