# The exit codes of every program (docs/programs.md): a bad command line and a missing case
# file are exit 2, with one log line naming the program. Label unit (each a few milliseconds).
set(_programs_cases fluid_solver solid_solver fem_solid coupler fake_fluid fake_solid)
foreach(program ${_programs_cases} fsi_keys fsi_conform)
  if(NOT TARGET ${program})
    continue()
  endif()
  # Every required option given, so that the unknown one is what is refused.
  set(_required "--case ${PROJECT_SOURCE_DIR}/tests/data/cases/minimal.toml")
  if(program STREQUAL "coupler")
    set(_required "--bind ipc:///nonexistent/coupler.ipc ${_required}")
  elseif(program STREQUAL "fsi_conform")
    set(_required "--solid /bin/true ${_required}")
  elseif(program STREQUAL "fsi_keys")
    set(_required "")
  endif()
  add_test(NAME programs_${program}_unknown_option_exit_2
    COMMAND /bin/sh -c "$<TARGET_FILE:${program}> ${_required} --frobnicate 2>&1; echo exit=$?")
  if(program STREQUAL "fsi_keys")
    set(_expected "fsi_keys\\] error: usage: fsi_keys DIR.*exit=2")
  else()
    set(_expected "error: ${program}: .*--frobnicate.*exit=2")
  endif()
  set_tests_properties(programs_${program}_unknown_option_exit_2 PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "${_expected}")
endforeach()

# A case file that does not exist (the coupler also needs its --bind).
foreach(program ${_programs_cases})
  if(NOT TARGET ${program})
    continue()
  endif()
  set(_bind "")
  if(program STREQUAL "coupler")
    set(_bind "--bind ipc:///nonexistent/coupler.ipc")
  endif()
  add_test(NAME programs_${program}_missing_case_exit_2
    COMMAND /bin/sh -c "$<TARGET_FILE:${program}> ${_bind} --case no/such/case.toml --output ${CMAKE_CURRENT_BINARY_DIR}/programs_runs/${program} 2>&1; echo exit=$?")
  set_tests_properties(programs_${program}_missing_case_exit_2 PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "error: ${program}: .*no/such/case.toml.*exit=2")
endforeach()

# fsi_conform without its required --case; fsi_keys with a stray argument.
if(TARGET fsi_conform)
  add_test(NAME programs_fsi_conform_missing_option_exit_2
    COMMAND /bin/sh -c "$<TARGET_FILE:fsi_conform> --solid /bin/true 2>&1; echo exit=$?")
  set_tests_properties(programs_fsi_conform_missing_option_exit_2 PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "error: fsi_conform: .*--case.*fsi_conform --help.*exit=2")
endif()
if(TARGET fsi_keys)
  add_test(NAME programs_fsi_keys_stray_argument_exit_2
    COMMAND /bin/sh -c "$<TARGET_FILE:fsi_keys> ${CMAKE_CURRENT_BINARY_DIR}/programs_runs/keys extra 2>&1; echo exit=$?")
  set_tests_properties(programs_fsi_keys_stray_argument_exit_2 PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "usage: fsi_keys DIR.*exit=2")
endif()
