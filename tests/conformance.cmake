# The conformance kit (conformance/README.md) against every solid of the project (label
# conformance;integration): fsi_conform must pass against solid_solver, the free rigid
# fake_solid and, where it is built, fem_solid; and it must fail the deliberately broken fake
# solids, naming the obligation. Driver: tests/conformance/conformance_runs.py (asserts the
# kit's exit code and verdict lines). Each test starts the solid a few times, short runs.
set(FSI_KIT ${PROJECT_BINARY_DIR}/conformance/fsi_conform)
set(FSI_KIT_DRIVER ${CMAKE_CURRENT_SOURCE_DIR}/conformance/conformance_runs.py)
set(FSI_KIT_CASES ${CMAKE_CURRENT_SOURCE_DIR}/conformance)
set(FSI_KIT_WORK ${CMAKE_CURRENT_BINARY_DIR}/conformance_runs)
set(FSI_FAKE_SOLID ${PROJECT_BINARY_DIR}/coupler/fake_solid)
set(FSI_PD_SOLID ${PROJECT_BINARY_DIR}/solid_solver/solid_solver)

# fsi_conform_test(NAME EXIT <code> [EXPECT regex...] [REJECT regex...] ARGS kit arguments...)
function(fsi_conform_test name)
  cmake_parse_arguments(T "" "EXIT" "EXPECT;REJECT;ARGS;REQUIRES" ${ARGN})
  set(checks)
  foreach(pattern ${T_EXPECT})
    list(APPEND checks --expect ${pattern})
  endforeach()
  foreach(pattern ${T_REJECT})
    list(APPEND checks --reject ${pattern})
  endforeach()
  add_test(NAME conformance_${name}
    COMMAND /usr/bin/python3 ${FSI_KIT_DRIVER} --kit ${FSI_KIT} --exit ${T_EXIT} ${checks}
      -- ${T_ARGS} --keep ${FSI_KIT_WORK}/${name})
  set_tests_properties(conformance_${name} PROPERTIES
    LABELS "conformance;integration" TIMEOUT 120
    ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive"
    REQUIRED_FILES "${FSI_KIT};${T_REQUIRES}")
endfunction()

# The reference solids pass every check they can run.
fsi_conform_test(fake_solid EXIT 0
  EXPECT "^PASS handshake: " "^PASS points.coverage: " "^PASS translation: " "^PASS rotation: "
         "^PASS abort.vanished: " "15 passed, 0 failed"
  REJECT "^FAIL "
  REQUIRES ${FSI_FAKE_SOLID}
  ARGS --solid ${FSI_FAKE_SOLID} --case ${FSI_KIT_CASES}/plate_fake.toml)
fsi_conform_test(solid_solver EXIT 0
  EXPECT "^PASS handshake: " "^PASS points.volume: " "^PASS translation: " "^PASS energy: "
         "^PASS windows: " "^PASS rotation: " "^PASS reactions: " "16 passed, 0 failed"
  REJECT "^FAIL " "^SKIP "
  REQUIRES ${FSI_PD_SOLID}
  ARGS --solid ${FSI_PD_SOLID} --case ${FSI_KIT_CASES}/plate_pd.toml
       --support-case ${FSI_KIT_CASES}/plate_pd_clamped.toml)

# The broken fake solids fail, with the obligation named.
fsi_conform_test(broken_force_sign EXIT 1
  EXPECT "^FAIL translation: .*largest error 2 relative.*\\(obligation 5\\)$"
         "^FAIL energy: .*\\(obligation 6\\)$" "^FAIL rotation: .*\\(obligation 5\\)$"
         "0 passed, 3 failed"
  REQUIRES ${FSI_FAKE_SOLID}
  ARGS --solid ${FSI_FAKE_SOLID} --case ${FSI_KIT_CASES}/plate_fake.toml
       --set solid.broken=force_sign --only translation,energy,rotation)
fsi_conform_test(broken_missing_face EXIT 1
  EXPECT "^FAIL points.coverage: the lattice site \\(0.292, 0\\) of the band region .* has no point within .*\\(obligation 4\\)$"
         "^FAIL points.volume: the volumes sum to 0.0008 m\\^2, the band's area is 0.00096 m\\^2 .*\\(obligation 4\\)$"
         "^PASS points.ids: 200 points" "3 passed, 2 failed"
  REQUIRES ${FSI_FAKE_SOLID}
  ARGS --solid ${FSI_FAKE_SOLID} --case ${FSI_KIT_CASES}/plate_fake.toml
       --set solid.broken=missing_face --only points)

# Record and replay (check 10): the translation run of solid_solver recorded, replayed bit for
# bit; replayed against a stiffer plate, the first difference is reported.
set(FSI_KIT_RECORD ${FSI_KIT_WORK}/solid_solver_translation.rec)
fsi_conform_test(record EXIT 0
  EXPECT "^PASS translation: " "1 passed, 0 failed"
  REQUIRES ${FSI_PD_SOLID}
  ARGS --solid ${FSI_PD_SOLID} --case ${FSI_KIT_CASES}/plate_pd.toml --only translation
       --record ${FSI_KIT_RECORD})
fsi_conform_test(replay EXIT 0
  EXPECT "^PASS replay: 25 recorded messages replayed: the 11 Advanced messages are bit-identical"
  REQUIRES ${FSI_PD_SOLID}
  ARGS --solid ${FSI_PD_SOLID} --case ${FSI_KIT_CASES}/plate_pd.toml --replay ${FSI_KIT_RECORD})
fsi_conform_test(replay_differs EXIT 1
  EXPECT "^FAIL replay: first difference from the recording: window 0, accelerations, point 0 \\(index 0\\), component 0: recorded .*, replayed .* \\(obligation 10\\)$"
  REQUIRES ${FSI_PD_SOLID}
  ARGS --solid ${FSI_PD_SOLID} --case ${FSI_KIT_CASES}/plate_pd.toml --replay ${FSI_KIT_RECORD}
       --set solid.material.youngs_modulus=2e6)
set_tests_properties(conformance_record PROPERTIES FIXTURES_SETUP fsi_kit_record)
set_tests_properties(conformance_replay conformance_replay_differs PROPERTIES
  FIXTURES_REQUIRED fsi_kit_record)

# The finite-element solid, where it is built (FSI_BUILD_FEM and deal.II). Against a fluid
# lattice of 2 mm (the paper's plate resolution): the rotation check then measures 0.42 % of
# the displacement. At the kit's default 4 mm it measures 1.32 % (over its 1 %): the kit's
# force is constant over each 4 mm lattice cell while a rigid rotation's load varies across it,
# and the plate is three cells wide; the error does not change with the element size (2 mm or
# 1 mm), so it is the sampling's, not the solid's (docs/fem_solid.md §5).
if(TARGET fem_solid)
  set(FSI_FEM_SOLID ${PROJECT_BINARY_DIR}/fem_solid/fem_solid)
  fsi_conform_test(fem_solid EXIT 0
    EXPECT "^PASS handshake: " "^PASS points.coverage: " "^PASS translation: " "^PASS rotation: "
           "^PASS reactions: " "16 passed, 0 failed"
    REJECT "^FAIL " "^SKIP "
    REQUIRES ${FSI_FEM_SOLID}
    ARGS --solid ${FSI_FEM_SOLID} --case ${FSI_KIT_CASES}/plate_fem.toml
         --support-case ${FSI_KIT_CASES}/plate_fem_clamped.toml
         --spacing 0.002 --band-depth 0.0072)
endif()

# The traffic of a real coupled run (fluid_solver + solid_solver, the plate scene's first 10
# windows) recorded by the coupler (run_case.py --record) and the fluid's side of it replayed
# against solid_solver alone: every Advanced bit-identical (obligation 10).
if(TARGET fluid_solver AND TARGET coupler)
  set(FSI_KIT_COUPLED ${FSI_KIT_WORK}/coupled_run)
  add_test(NAME conformance_record_coupled_run
    COMMAND ${CMAKE_COMMAND} -E env OMP_NUM_THREADS=1
      /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/run_case.py --build-dir ${PROJECT_BINARY_DIR}
      ${PROJECT_SOURCE_DIR}/cases/dam_break_elastic_plate.toml --output ${FSI_KIT_COUPLED}/run
      --force --quiet --set case.t_end=0.004 --record ${FSI_KIT_COUPLED}/plate.rec)
  set_tests_properties(conformance_record_coupled_run PROPERTIES
    LABELS "conformance;integration" TIMEOUT 120 FIXTURES_SETUP fsi_kit_coupled_record)
  fsi_conform_test(replay_coupled_run EXIT 0
    EXPECT "^PASS replay: .* the 11 Advanced messages are bit-identical" "1 passed, 0 failed"
    REJECT "^FAIL "
    REQUIRES ${FSI_PD_SOLID}
    ARGS --solid ${FSI_PD_SOLID} --case ${PROJECT_SOURCE_DIR}/cases/dam_break_elastic_plate.toml
         --replay ${FSI_KIT_COUPLED}/plate.rec)
  set_tests_properties(conformance_replay_coupled_run PROPERTIES
    FIXTURES_REQUIRED fsi_kit_coupled_record)
endif()
