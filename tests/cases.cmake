# Every shipped case runs to its end at its defaults (label slow): scripts/run_case.py starts
# the programs the case needs, exactly as `./fsi run CASE` does, and exits non-zero when a run
# stops early (a density collapse, a particle leaving the domain, a peer that dies). The
# checks of what a run computes are the verification and validation tests of each area; this
# one asks only that the defaults a user starts from reach t_end. Cases of the finite-element
# solid (solid.program = "fem_solid") are registered when fem_solid is built.
file(GLOB FSI_SHIPPED_CASES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cases/*.toml)
foreach(case_file ${FSI_SHIPPED_CASES})
  get_filename_component(case_name ${case_file} NAME_WE)
  file(READ ${case_file} case_text)
  if(case_text MATCHES "program *= *\"fem_solid\"" AND NOT TARGET fem_solid)
    continue()
  endif()
  add_test(NAME case_runs_to_end_${case_name}
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/run_case.py
      --build-dir ${PROJECT_BINARY_DIR} ${case_file}
      --output ${CMAKE_CURRENT_BINARY_DIR}/case_runs/${case_name} --force --quiet)
  set_tests_properties(case_runs_to_end_${case_name} PROPERTIES LABELS slow TIMEOUT 7200)
endforeach()
