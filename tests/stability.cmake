# Stability tests (docs/stability.md): the classic failures of particle methods and of explicit
# partitioned coupling. Every test carries label "stability", plus "verification" when it is in
# the default set (bounded: well under a minute or two each) or "slow" for the full studies.
# The checks are scripts/stability.py; its subcommands print PASS/FAIL lines.
set(FSI_STAB_PY /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/stability.py)
set(FSI_STAB_SH "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/stability.py") # inside sh -c
set(FSI_STAB_OUT ${CMAKE_BINARY_DIR}/stability_runs)
set(FSI_STAB_DATA ${PROJECT_SOURCE_DIR}/tests/stability)

if(TARGET fsi_fluid)
  # Driver of the tensile-instability scene (a fluid scene with an initial state the case-file
  # schema has no key for).
  add_executable(stability_tensile_box ${FSI_STAB_DATA}/tensile_box.cpp)
  target_link_libraries(stability_tensile_box PRIVATE fsi_fluid fsi_project_options)
endif()

if(TARGET fluid_solver)
  set(_fluid $<TARGET_FILE:fluid_solver>)
  set(_still ${PROJECT_SOURCE_DIR}/cases/hydrostatic_tank.toml)

  # 1. Still water for 20 s at dx = H/10: energy and peak speed over 15-20 s not above 1.25
  # times their maxima over 5-10 s, particle pressure RMS deviation from rho g depth < 5 % of rho g H,
  # no wall-guard event, no particle outside the tank.
  add_test(NAME stability_still_water
    COMMAND sh -c "${_fluid} --case ${_still} --output ${FSI_STAB_OUT}/still --force --quiet --set fluid.dx=0.02 --set case.t_end=20 --set case.output_interval=0.1 --set case.probe_interval=0.01 && ${FSI_STAB_SH} still ${FSI_STAB_OUT}/still --check")
  set_tests_properties(stability_still_water PROPERTIES LABELS "stability;verification" TIMEOUT 900
    ENVIRONMENT OMP_NUM_THREADS=1)
  # The same at dx = H/20 (label slow). Without a tension treatment it failed: two slowly
  # growing circulation cells raised the kinetic energy 1.8 times between the windows, under
  # every density-filter variant; the surface rows' tension drove them. With the case's
  # treatment of the free-surface cases (p >= 0) the ratio is 0.85 (docs/stability.md, test 1).
  add_test(NAME stability_still_water_fine
    COMMAND sh -c "${_fluid} --case ${_still} --output ${FSI_STAB_OUT}/still_fine --force --quiet --set fluid.dx=0.01 --set case.t_end=20 --set case.output_interval=0.1 --set case.probe_interval=0.01 && ${FSI_STAB_SH} still ${FSI_STAB_OUT}/still_fine --check")
  set_tests_properties(stability_still_water_fine PROPERTIES LABELS "stability;slow" TIMEOUT 3600
    ENVIRONMENT OMP_NUM_THREADS=1)
endif()

if(TARGET stability_tensile_box)
  set(_tensile ${FSI_STAB_PY} tensile --driver $<TARGET_FILE:stability_tensile_box> --case ${FSI_STAB_DATA}/tensile_box.toml)

  # 2. Tensile instability, default set: in the sealed box under tension (rho = 0.99 rho0, no
  # dissipation) the textbook SPH gradient and the plain ULPH operator (2-23) both clump (1st
  # percentile of nearest distances < 0.5 dx), while ULPH with the artificial stress
  # (fluid.artificial_stress = 0.2) keeps every nearest distance >= 0.7 dx; with the figure.
  # Plain ULPH is asserted to clump because it does (docs/stability.md, test 2): it is the
  # remedy, not the operator, that keeps the lattice.
  add_test(NAME stability_tensile_instability
    COMMAND ${_tensile} --workdir ${FSI_STAB_OUT}/tensile --gradient ulph_as sph ulph --expect ulph_as:regular sph:clumped ulph:clumped --png ${FSI_STAB_OUT}/tensile_box.png --check)
  set_tests_properties(stability_tensile_instability PROPERTIES LABELS "stability;verification"
    TIMEOUT 600 ENVIRONMENT OMP_NUM_THREADS=1)
  # 2. Control: the same box compressed (rho = 1.01 rho0) keeps the plain ULPH lattice regular
  # (every nearest distance >= 0.7 dx), so the scene itself is sound.
  add_test(NAME stability_tensile_control
    COMMAND ${_tensile} --workdir ${FSI_STAB_OUT}/tensile_control --gradient ulph --density-ratio 1.01 --set case.t_end=0.05 --expect ulph:regular --check)
  set_tests_properties(stability_tensile_control PROPERTIES LABELS "stability;verification"
    TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1)
  # 2. Label slow: the same box with the shipped cases' artificial viscosity (alpha = 0.1) run
  # to 0.5 s (the tension has gone by 0.1 s, the arrangement left is what it made): ULPH with
  # the artificial stress not clumped (1st percentile >= 0.5 dx), ULPH and SPH clumped.
  add_test(NAME stability_tensile_damped
    COMMAND ${_tensile} --workdir ${FSI_STAB_OUT}/tensile_damped --gradient ulph_as sph ulph --set case.t_end=0.5 --set case.output_interval=0.05 --set fluid.artificial_viscosity=0.1 --expect ulph_as:unclumped sph:clumped ulph:clumped --png ${FSI_STAB_OUT}/tensile_damped.png --check)
  set_tests_properties(stability_tensile_damped PROPERTIES LABELS "stability;slow"
    TIMEOUT 1800 ENVIRONMENT OMP_NUM_THREADS=1)
endif()

if(TARGET fluid_solver)
  # 5. Fluid: a fixed time step above the limit is refused, naming both (exit 2).
  add_test(NAME stability_fluid_rejects_time_step
    COMMAND sh -c "${_fluid} --case ${_still} --output ${FSI_STAB_OUT}/fluid_bad_dt --force --quiet --set fluid.time_step=0.01 2>&1; echo exit=$?")
  set_tests_properties(stability_fluid_rejects_time_step PROPERTIES LABELS "stability;verification"
    TIMEOUT 60 PASS_REGULAR_EXPRESSION "fluid.time_step = 0.01 s exceeds the stable limit [0-9.e-]+ s.*exit=2")
  # 5. Fluid blow-up: the largest admissible CFL number (1.0, four times the default) makes
  # still water with the paper's equation of state blow up (with the shipped cases' p >= 0 the
  # same step is stable: tests/stability/still_water_paper_eos.toml); stopped within 1000 steps with time, step, particle and cause, exit 1,
  # and fluid.h5 ends with the state of the step before the failing one.
  add_test(NAME stability_fluid_blowup
    COMMAND ${FSI_STAB_PY} blowup --program fluid --h5 ${FSI_STAB_OUT}/fluid_blowup/fluid.h5 --last-good --early-steps 1000 --check -- ${_fluid} --case ${FSI_STAB_DATA}/still_water_paper_eos.toml --output ${FSI_STAB_OUT}/fluid_blowup --force --quiet --set fluid.dx=0.02 --set fluid.cfl=1.0)
  set_tests_properties(stability_fluid_blowup PROPERTIES LABELS "stability;verification"
    TIMEOUT 120 ENVIRONMENT OMP_NUM_THREADS=1)
endif()

if(TARGET solid_solver)
  # 5. Solid: a fixed step above dt_crit is refused: solid_rejects_unstable_time_step
  # (tests/solid.cmake). Blow-up: the vibrating beam struck at the P-wave speed (tip velocity
  # 3000 m/s, Saint Venant-Kirchhoff, dt = dt_crit): stopped within 1000 steps with particle,
  # time, step and cause, exit 1, solid.h5 opens and holds only finite values.
  set(_solid_blowup ${FSI_STAB_PY} blowup --program solid --early-steps 1000 --check)
  set(_solid_blowup_run $<TARGET_FILE:solid_solver> --case ${PROJECT_SOURCE_DIR}/cases/beam_vibration.toml --force --quiet --set solid.time_step_safety=1.0 --set solid.material.model=saint_venant_kirchhoff --set "solid.initial_velocity.velocity=[0.0, 3000.0]" --set case.t_end=0.01)
  # The detecting step is undone (SolidModel::step), so the last snapshot is the last good step.
  add_test(NAME stability_solid_blowup
    COMMAND ${_solid_blowup} --last-good --h5 ${FSI_STAB_OUT}/solid_blowup/solid.h5 -- ${_solid_blowup_run} --output ${FSI_STAB_OUT}/solid_blowup)
  set_tests_properties(stability_solid_blowup PROPERTIES LABELS "stability;verification"
    TIMEOUT 120 ENVIRONMENT OMP_NUM_THREADS=1)
endif()

if(TARGET fluid_solver AND TARGET solid_solver AND TARGET coupler)
  set(_run_case "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/run_case.py --build-dir ${PROJECT_BINARY_DIR}")
  set(_plate ${PROJECT_SOURCE_DIR}/tests/data/fsi/plate_in_water.toml)
  set(_coupled_bins "${PROJECT_BINARY_DIR}/coupler/coupler;${PROJECT_BINARY_DIR}/fluid_solver/fluid_solver;${PROJECT_BINARY_DIR}/solid_solver/solid_solver")

  # 5. Coupled run: a fixed fluid or solid time step above its limit is refused by that
  # program (both numbers in the message); run_case.py stops the others and exits non-zero.
  add_test(NAME stability_fsi_rejects_fluid_time_step
    COMMAND sh -c "${_run_case} ${_plate} --output ${FSI_STAB_OUT}/fsi_bad_fluid_dt --force --quiet --set fluid.time_step=0.01 2>&1; echo exit=$?")
  set_tests_properties(stability_fsi_rejects_fluid_time_step PROPERTIES LABELS "stability;verification"
    TIMEOUT 120 REQUIRED_FILES "${_coupled_bins}"
    PASS_REGULAR_EXPRESSION "fluid_solver .*exited with code 2.*fluid.time_step = 0.01 s exceeds the stable limit [0-9.e-]+ s.*exit=2")
  add_test(NAME stability_fsi_rejects_solid_time_step
    COMMAND sh -c "${_run_case} ${_plate} --output ${FSI_STAB_OUT}/fsi_bad_solid_dt --force --quiet --set solid.time_step=0.01 2>&1; echo exit=$?")
  set_tests_properties(stability_fsi_rejects_solid_time_step PROPERTIES LABELS "stability;verification"
    TIMEOUT 120 REQUIRED_FILES "${_coupled_bins}"
    PASS_REGULAR_EXPRESSION "solid_solver .*exited with code 2.*exceeds the stability limit dt_crit = [0-9.e-]+ s.*exit=2")

  # 5. Coupled blow-up of the solid: solid substeps at dt_crit (time_step_safety = 1.0, the
  # largest admitted) with windows of one fluid step; the fluid load makes the plate unstable
  # (docs/fsi.md). The solid stops within 1000 steps, the coupler forwards it, every process
  # exits non-zero and the message names solid_solver, particle, step and cause; solid.h5
  # opens and its last snapshot is the last good step (the failing step is undone).
  set(_fsi_solid_blowup ${FSI_STAB_PY} blowup --program solid_solver --early-steps 1000 --check)
  set(_dir ${FSI_STAB_OUT}/fsi_solid_blowup)
  add_test(NAME stability_fsi_solid_blowup
    COMMAND ${_fsi_solid_blowup} --last-good --h5 ${_dir}/solid/solid.h5 -- /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/run_case.py --build-dir ${PROJECT_BINARY_DIR} ${_plate} --output ${_dir} --force --quiet --set solid.time_step_safety=1.0 --set coupling.window=1.6e-4 --set case.t_end=0.05)
  set_tests_properties(stability_fsi_solid_blowup PROPERTIES LABELS "stability;verification" TIMEOUT 300
    ENVIRONMENT OMP_NUM_THREADS=1 REQUIRED_FILES "${_coupled_bins}")

  # 4. Coupling stability, default set: the plate in water at rho_s/rho_f = 0.5 is stable with
  # windows of one fluid step (1.6e-4 s), its interface energy well below the coupler's trigger,
  # and unstable with 1.28e-2 s windows (window limit); at rho_s/rho_f = 0.1 windows of one fluid
  # step are unstable (added-mass limit). Each unstable run must stop by itself (exit non-zero)
  # with a message naming the process and the cause, both HDF5 files open with finite last
  # snapshots, the stopped side's is its last good step. 0.5 with 3.2e-3 s windows (exit 0 with
  # a wrong result before the coupler's interface-energy check) must be stopped by that check.
  set(_coupling ${FSI_STAB_PY} coupling --build-dir ${PROJECT_BINARY_DIR} --case ${_plate})
  add_test(NAME stability_coupling_limit
    COMMAND ${_coupling} --workdir ${FSI_STAB_OUT}/coupling_limit --t-end 0.15 --expect 0.5:1.6e-4:stable_energy 0.5:1.28e-2:unstable 0.1:1.6e-4:unstable 0.5:3.2e-3:energy --check)
  set_tests_properties(stability_coupling_limit PROPERTIES LABELS "stability;verification"
    TIMEOUT 900 ENVIRONMENT OMP_NUM_THREADS=1 REQUIRED_FILES "${_coupled_bins}")
  # The same added-mass point with the coupler's energy check off: the fluid must stop it by
  # itself, and fluid.h5 must end with the step before the failing one (restored state).
  add_test(NAME stability_coupling_limit_solver_check
    COMMAND ${_coupling} --workdir ${FSI_STAB_OUT}/coupling_limit_solver --t-end 0.15 --expect 0.1:1.6e-4:unstable --set coupling.energy_check=false --check)
  set_tests_properties(stability_coupling_limit_solver_check PROPERTIES LABELS "stability;verification"
    TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1 REQUIRED_FILES "${_coupled_bins}")
  # The same point with the coupler's interface-residual check switched on (off by default,
  # docs/stability.md section 4): it stops the run on the alternating growth of the interface
  # residual (t = 0.001 s, before the energy check at 0.0027 s), same stop guarantees.
  add_test(NAME stability_coupling_limit_residual_check
    COMMAND ${_coupling} --workdir ${FSI_STAB_OUT}/coupling_limit_residual --t-end 0.15 --expect 0.1:1.6e-4:residual --set coupling.residual_check=true --check)
  set_tests_properties(stability_coupling_limit_residual_check PROPERTIES LABELS "stability;verification"
    TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1 REQUIRED_FILES "${_coupled_bins}")

  # 4. The maps (label slow): density ratio 0.1 ... 10 x six windows, 0.2 s, serial and
  # parallel scheme; PNG and CSV (the figures of docs/stability.md). The parallel runs are
  # judged against the serial reference (its smallest stable window at each ratio).
  # --check-map asserts what the method guarantees of a whole map, not where its limits lie
  # (stability.py check_map): a stable point stays stable with a heavier solid (the
  # added-mass instability weakens with rho_s / rho_f), no stable run is stopped by the
  # interface-energy check (its trigger is a physical bound), and the parallel scheme (the
  # serial one with forces a window late) is stable nowhere the serial one is not.
  set(_map_args --t-end 0.2 --ratio 0.1 0.25 0.5 1 2 5 10 --window 1.6e-4 8e-4 1.6e-3 3.2e-3 6.4e-3 1.28e-2)
  add_test(NAME stability_coupling_map_serial
    COMMAND ${_coupling} --scheme serial --workdir ${FSI_STAB_OUT}/coupling_map_serial ${_map_args} --png ${FSI_STAB_OUT}/coupling_map_serial.png --csv ${FSI_STAB_OUT}/coupling_map_serial.csv --check-map --check)
  add_test(NAME stability_coupling_map_parallel
    COMMAND ${_coupling} --scheme parallel --workdir ${FSI_STAB_OUT}/coupling_map_parallel ${_map_args} --reference-csv ${FSI_STAB_OUT}/coupling_map_serial.csv --png ${FSI_STAB_OUT}/coupling_map_parallel.png --csv ${FSI_STAB_OUT}/coupling_map_parallel.csv --check-map --check)
  set_tests_properties(stability_coupling_map_serial stability_coupling_map_parallel PROPERTIES
    LABELS "stability;slow" TIMEOUT 7200 ENVIRONMENT OMP_NUM_THREADS=1
    REQUIRED_FILES "${_coupled_bins}")
  set_tests_properties(stability_coupling_map_parallel PROPERTIES
    DEPENDS stability_coupling_map_serial)
endif()
