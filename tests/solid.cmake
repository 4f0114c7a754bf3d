# Verification and validation runs of the NOSB-PD solid (docs/solid.md). Each test runs the
# real solid_solver on a case file and checks the result with scripts/solid_validation.py.
# verification: bounded (each well under a minute on 2 cores); slow: the full studies.
if(TARGET solid_solver)
  set(_solid_runs ${CMAKE_CURRENT_BINARY_DIR}/solid_runs)
  set(_solid_check /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/solid_validation.py)
  set(_solid_bin $<TARGET_FILE:solid_solver>)

  # Cantilever at dx = 0.02 m (620 particles, adaptive dynamic relaxation to a relative
  # residual of 1e-7): tip deflection and whole field against the Timoshenko & Goodier field
  # (measured: +1.34 % tip, 1.38 % field L2; the error is O(dx^2), +5.9 % at dx = 0.04,
  # +0.32 % at 0.01); bound 2 % each.
  add_test(NAME solid_cantilever_coarse
    COMMAND /bin/sh -c "${_solid_bin} --case ${PROJECT_SOURCE_DIR}/cases/cantilever.toml --output ${_solid_runs}/cantilever_coarse --force --quiet --set solid.dx=0.02 && ${_solid_check} cantilever ${_solid_runs}/cantilever_coarse --max-tip-error 0.02 --max-field-error 0.02")
  set_tests_properties(solid_cantilever_coarse PROPERTIES LABELS verification TIMEOUT 120)

  # Free vibration, 10 periods without damping: total energy drift < 1 %.
  add_test(NAME solid_beam_vibration_energy
    COMMAND /bin/sh -c "${_solid_bin} --case ${PROJECT_SOURCE_DIR}/cases/beam_vibration.toml --output ${_solid_runs}/beam_vibration --force --quiet && ${_solid_check} vibration ${_solid_runs}/beam_vibration --max-drift 0.01")
  set_tests_properties(solid_beam_vibration_energy PROPERTIES LABELS verification TIMEOUT 180)

  # Mode I crack from the pre-notch: damage along the notch line, crack through, no NaN.
  add_test(NAME solid_notched_plate_crack_path
    COMMAND /bin/sh -c "${_solid_bin} --case ${PROJECT_SOURCE_DIR}/cases/notched_plate.toml --output ${_solid_runs}/notched_plate --force --quiet && ${_solid_check} notch ${_solid_runs}/notched_plate --check")
  set_tests_properties(solid_notched_plate_crack_path PROPERTIES LABELS verification TIMEOUT 120)

  # A fixed time step above the stability limit is refused with both numbers, exit code 2.
  add_test(NAME solid_rejects_unstable_time_step
    COMMAND /bin/sh -c "${_solid_bin} --case ${PROJECT_SOURCE_DIR}/cases/beam_vibration.toml --output ${_solid_runs}/bad_dt --force --quiet --set solid.time_step=1e-3 2>&1; echo exit=$?")
  set_tests_properties(solid_rejects_unstable_time_step PROPERTIES LABELS verification
    PASS_REGULAR_EXPRESSION "solid.time_step = 0.001: exceeds the stability limit dt_crit = [0-9.e-]+ s.*exit=2")

  # A typo in a solid key is reported with file and line (strict reader), exit code 2.
  add_test(NAME solid_rejects_unknown_key
    COMMAND /bin/sh -c "${_solid_bin} --case ${PROJECT_SOURCE_DIR}/cases/cantilever.toml --output ${_solid_runs}/bad_key --force --quiet --set solid.horizon_factr=3 2>&1; echo exit=$?")
  set_tests_properties(solid_rejects_unknown_key PROPERTIES LABELS verification
    PASS_REGULAR_EXPRESSION "horizon_factr.*exit=2")

  # Adaptive dynamic relaxation reaches a relative residual below the case tolerance (the run
  # logs "converged"; without it the run would end at the iteration limit with a warning).
  add_test(NAME solid_cantilever_relaxation_converges
    COMMAND /bin/sh -c "${_solid_bin} --case ${PROJECT_SOURCE_DIR}/cases/cantilever.toml --output ${_solid_runs}/cantilever_relaxation --force --set solid.dx=0.04 2>&1"
  )
  set_tests_properties(solid_cantilever_relaxation_converges PROPERTIES LABELS verification
    TIMEOUT 60 PASS_REGULAR_EXPRESSION "converged: relative residual [0-9.e-]+ < 1e-07"
    FAIL_REGULAR_EXPRESSION "not converged")

  # Drucker-Prager plane-strain compression: the axial stress plateaus at the analytic limit
  # q(c, phi, psi) (66.99 kPa). Measured +5.07 % at dx = 0.005 (interior sigma_xx = -1.5 kPa of
  # lateral confinement from the nonlocal free sides), +2.03 % at dx = 0.0025; bound 7 %, the
  # plateau flat within 7 %, elastic slope within 5 % of E / (1 - nu^2).
  add_test(NAME solid_drucker_prager_plateau
    COMMAND /bin/sh -c "${_solid_bin} --case ${PROJECT_SOURCE_DIR}/cases/drucker_prager_compression.toml --output ${_solid_runs}/drucker_prager --force --quiet && ${_solid_check} drucker_prager ${_solid_runs}/drucker_prager --max-plateau-error 0.07")
  set_tests_properties(solid_drucker_prager_plateau PROPERTIES LABELS verification TIMEOUT 120)

  # Zero-energy modes over ~100 periods (cases/beam_hourglass.toml, nonlinear, point-loaded,
  # undamped): the hourglass indicator grows without the control (measured 0.14 -> 0.87) and
  # stays bounded with it (0.077 throughout). Two runs of ~5 s CPU each.
  add_test(NAME solid_hourglass_long_run
    COMMAND /bin/sh -c "${_solid_bin} --case ${PROJECT_SOURCE_DIR}/cases/beam_hourglass.toml --output ${_solid_runs}/hourglass_on --force --quiet && ${_solid_bin} --case ${PROJECT_SOURCE_DIR}/cases/beam_hourglass.toml --output ${_solid_runs}/hourglass_off --force --quiet --set solid.stabilisation.coefficient=0 && ${_solid_check} hourglass ${_solid_runs}/hourglass_off ${_solid_runs}/hourglass_on --check --png ${_solid_runs}/hourglass.png")
  set_tests_properties(solid_hourglass_long_run PROPERTIES LABELS verification TIMEOUT 300)

  # Slow: convergence of the cantilever over dx = 0.04, 0.02, 0.01 m: the error must shrink at
  # every refinement and be below 1 % at the finest (measured +5.87, +1.34, +0.32 %).
  add_test(NAME solid_cantilever_convergence
    COMMAND ${_solid_check} convergence --solver ${_solid_bin} --case ${PROJECT_SOURCE_DIR}/cases/cantilever.toml --dx 0.04 0.02 0.01 --workdir ${_solid_runs}/convergence --png ${_solid_runs}/cantilever_convergence.png --max-final-error 0.01 --monotone)
  set_tests_properties(solid_cantilever_convergence PROPERTIES LABELS slow TIMEOUT 1200)
endif()
