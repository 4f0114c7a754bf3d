# FSI tests (adapters/, cases/dam_break_elastic_plate.toml): the interface physics at library
# level (unit / verification) and real coupled runs of the three programs (integration).
file(GLOB FSI_ADAPTER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/adapters/test_*.cpp)
foreach(test_source ${FSI_ADAPTER_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  fsi_add_gtest(fsi_${test_name} ${test_source} "fsi_fluid_adapter;fsi_solid_adapter" unit)
endforeach()

# Coupled runs of the three real programs (label integration), a few seconds each.
set(FSI_RUNS_DRIVER ${CMAKE_CURRENT_SOURCE_DIR}/integration/fsi/fsi_runs.py)
foreach(scenario window1 window10 parallel tcp dam_break dam_break_window1 dam_break_parallel)
  add_test(NAME fsi_integration_${scenario}
    COMMAND /usr/bin/python3 ${FSI_RUNS_DRIVER} ${scenario}
      --build-dir ${PROJECT_BINARY_DIR}
      --source-dir ${PROJECT_SOURCE_DIR}
      --work-dir ${CMAKE_CURRENT_BINARY_DIR}/fsi_runs/${scenario})
  set_tests_properties(fsi_integration_${scenario} PROPERTIES
    LABELS integration TIMEOUT 300
    REQUIRED_FILES "${PROJECT_BINARY_DIR}/coupler/coupler;${PROJECT_BINARY_DIR}/fluid_solver/fluid_solver;${PROJECT_BINARY_DIR}/solid_solver/solid_solver")
endforeach()

# The plate, gate and baffle scenes (cases/dam_break_elastic_plate.toml, antoci_gate.toml,
# elastic_gate.toml, breaking_baffle.toml): a short coarse run each (label integration,
# < ~1 min; the plate to 0.17 s) and the full case (label slow): no NaN, no wall-guard event,
# no fluid particle in a rigid wall or in the solid (solid volume fraction > 1/2, the
# solid-guard events counted); the full baffle run must show a crack.
set(FSI_SCENES_DRIVER ${CMAKE_CURRENT_SOURCE_DIR}/integration/fsi/scene_runs.py)
foreach(scene dam_break_elastic_plate antoci_gate elastic_gate breaking_baffle)
  foreach(length short full)
    if(length STREQUAL "full")
      set(scene_flag --full)
      set(scene_label slow)
      set(scene_timeout 3600)
    else()
      set(scene_flag "")
      set(scene_label integration)
      set(scene_timeout 300)
      if(scene STREQUAL "dam_break_elastic_plate")
        set(scene_timeout 960) # the collapse to the run-up: ~50 s quiet, minutes when loaded
      endif()
    endif()
    add_test(NAME fsi_scene_${scene}_${length}
      COMMAND /usr/bin/python3 ${FSI_SCENES_DRIVER} ${scene} ${scene_flag}
        --build-dir ${PROJECT_BINARY_DIR}
        --source-dir ${PROJECT_SOURCE_DIR}
        --work-dir ${CMAKE_CURRENT_BINARY_DIR}/fsi_scenes/${scene})
    set_tests_properties(fsi_scene_${scene}_${length} PROPERTIES
      LABELS ${scene_label} TIMEOUT ${scene_timeout}
      REQUIRED_FILES "${PROJECT_BINARY_DIR}/coupler/coupler;${PROJECT_BINARY_DIR}/fluid_solver/fluid_solver;${PROJECT_BINARY_DIR}/solid_solver/solid_solver")
  endforeach()
endforeach()

# The plate's tip against the four published histories (tests/validation/fsi/plate_tip.py
# --check: peak and its time within the published scatter of the published peaks, RMS from
# their mean no larger than any of them is from the other three's). Short (label integration):
# the coarse default to t = 0.3 s, past the latest published peak + its scatter (0.28 s).
# Full (label slow): to t = 0.7 s, the span of the published histories; the run must succeed
# and cover the whole span they share (--whole-span), over which the RMS is judged (spray that
# leaves the open tank at the top is removed and counted, docs/fluid.md, and no longer stops it).
# The published histories: ../shared/refdata beside the checkout, or -DFSI_REFDATA_DIR=DIR;
# without them the tests are skipped (plate_tip.py exits 77), not failed.
set(FSI_REFDATA_DIR ${PROJECT_SOURCE_DIR}/../shared/refdata CACHE PATH "Reference data folder (../shared/refdata)")
set(FSI_PLATE_TIP "${CMAKE_CURRENT_SOURCE_DIR}/validation/fsi/plate_tip.py --refdata ${FSI_REFDATA_DIR}")
set(FSI_PLATE_REFS "ls ${FSI_REFDATA_DIR}/walhorn_plate_tip_xdisp_*.csv >/dev/null 2>&1 || { echo SKIPPED: no published plate histories in ${FSI_REFDATA_DIR}; exit 77; }")
set(FSI_PLATE_RUN "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/run_case.py --build-dir ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/cases/dam_break_elastic_plate.toml --force --quiet --set case.output_interval=0.05")
foreach(length short full)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/fsi_validation/plate_tip_${length})
  if(length STREQUAL "short")
    add_test(NAME fsi_validation_plate_tip_short
      COMMAND sh -c "${FSI_PLATE_REFS}; ${FSI_PLATE_RUN} --output ${_out} --set case.t_end=0.3 && /usr/bin/python3 ${FSI_PLATE_TIP} ${_out} --check")
    set_tests_properties(fsi_validation_plate_tip_short PROPERTIES LABELS integration TIMEOUT 1200)
  else()
    add_test(NAME fsi_validation_plate_tip_full
      COMMAND sh -c "${FSI_PLATE_REFS}; ${FSI_PLATE_RUN} --output ${_out} --set case.t_end=0.7 && /usr/bin/python3 ${FSI_PLATE_TIP} ${_out} --check --whole-span")
    set_tests_properties(fsi_validation_plate_tip_full PROPERTIES LABELS slow TIMEOUT 3600)
  endif()
  set_tests_properties(fsi_validation_plate_tip_${length} PROPERTIES
    SKIP_RETURN_CODE 77
    REQUIRED_FILES "${PROJECT_BINARY_DIR}/coupler/coupler;${PROJECT_BINARY_DIR}/fluid_solver/fluid_solver;${PROJECT_BINARY_DIR}/solid_solver/solid_solver")
endforeach()
