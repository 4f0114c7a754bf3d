# Fluid verification (label verification, bounded time) and validation runs (label slow).
# Each runs fluid_solver on a case file and checks the output with scripts/fluid_validation.py;
# the commands are the ones documented in docs/fluid.md.
if(TARGET fluid_solver)
  set(FSI_FLUID_PY /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/fluid_validation.py)
  set(FSI_FLUID_OUT ${CMAKE_BINARY_DIR}/fluid_runs)

  # Still water for 2 s: bottom pressure within 2 % of rho g H, peak speed < 1 % of sqrt(g H),
  # no particle beyond a wall face. dx = H / 16 keeps it well under a minute.
  add_test(NAME fluid_hydrostatic_tank
    COMMAND sh -c "$<TARGET_FILE:fluid_solver> --case ${PROJECT_SOURCE_DIR}/cases/hydrostatic_tank.toml --output ${FSI_FLUID_OUT}/hydrostatic --force --quiet --set fluid.dx=0.0125 && ${FSI_FLUID_PY} hydrostatic ${FSI_FLUID_OUT}/hydrostatic --check")
  set_tests_properties(fluid_hydrostatic_tank PROPERTIES LABELS verification TIMEOUT 600)
  # The same still water and criteria with the one-evaluation time integrator
  # (fluid.integrator = "verlet"): it must hold the hydrostatic state as the default does.
  add_test(NAME fluid_hydrostatic_tank_verlet
    COMMAND sh -c "$<TARGET_FILE:fluid_solver> --case ${PROJECT_SOURCE_DIR}/cases/hydrostatic_tank.toml --output ${FSI_FLUID_OUT}/hydrostatic_verlet --force --quiet --set fluid.dx=0.0125 --set fluid.integrator=verlet && ${FSI_FLUID_PY} hydrostatic ${FSI_FLUID_OUT}/hydrostatic_verlet --check")
  set_tests_properties(fluid_hydrostatic_tank_verlet PROPERTIES LABELS verification TIMEOUT 600)

  # The free-surface treatment of tension (fluid.tension = "free_surface", pressure_floor = 0,
  # as the case ships): the tall column at a/dx = 20 reaches 0.25 s. The pressure floor alone
  # stops this run at t = 0.2355 s on a run-up film particle at 0.5 rho0 (docs/fluid.md
  # "Tension"); the run must end with exit code 0 and its probes at t_end.
  add_test(NAME fluid_tall_column_free_surface_tension
    COMMAND sh -c "$<TARGET_FILE:fluid_solver> --case ${PROJECT_SOURCE_DIR}/cases/dam_break_tall.toml --output ${FSI_FLUID_OUT}/tall_tension --force --quiet --set fluid.dx=0.0028575 --set case.t_end=0.25 --set case.output_interval=0.05 && tail -n 1 ${FSI_FLUID_OUT}/tall_tension/probes.csv | grep -q '^0[.]25,'")
  set_tests_properties(fluid_tall_column_free_surface_tension PROPERTIES LABELS verification TIMEOUT 600
    ENVIRONMENT OMP_NUM_THREADS=1)

  # A user error names the key and the value and exits with code 2.
  add_test(NAME fluid_bad_case_is_reported
    COMMAND sh -c "$<TARGET_FILE:fluid_solver> --case ${PROJECT_SOURCE_DIR}/cases/hydrostatic_tank.toml --output ${FSI_FLUID_OUT}/bad --force --quiet --set fluid.dx=-0.01; test $? -eq 2")
  set_tests_properties(fluid_bad_case_is_reported PROPERTIES LABELS integration TIMEOUT 60
    PASS_REGULAR_EXPRESSION "fluid\\.dx")

  # Poiseuille at three resolutions: observed order >= 2 between each pair (the viscous
  # operator and the no-slip ghosts are second order; fluid_validation.py POISEUILLE_ORDER).
  add_test(NAME fluid_poiseuille_convergence
    COMMAND sh -c "for dx in 0.1 0.05 0.025; do $<TARGET_FILE:fluid_solver> --case ${PROJECT_SOURCE_DIR}/cases/poiseuille.toml --output ${FSI_FLUID_OUT}/poiseuille_$dx --force --quiet --set fluid.dx=$dx || exit 1; done; ${FSI_FLUID_PY} poiseuille ${FSI_FLUID_OUT}/poiseuille_0.1 ${FSI_FLUID_OUT}/poiseuille_0.05 ${FSI_FLUID_OUT}/poiseuille_0.025 --check")
  set_tests_properties(fluid_poiseuille_convergence PROPERTIES LABELS slow TIMEOUT 3600)
  # The same order with the one-evaluation time integrator (the spatial error dominates).
  add_test(NAME fluid_poiseuille_convergence_verlet
    COMMAND sh -c "for dx in 0.1 0.05 0.025; do $<TARGET_FILE:fluid_solver> --case ${PROJECT_SOURCE_DIR}/cases/poiseuille.toml --output ${FSI_FLUID_OUT}/poiseuille_verlet_$dx --force --quiet --set fluid.dx=$dx --set fluid.integrator=verlet || exit 1; done; ${FSI_FLUID_PY} poiseuille ${FSI_FLUID_OUT}/poiseuille_verlet_0.1 ${FSI_FLUID_OUT}/poiseuille_verlet_0.05 ${FSI_FLUID_OUT}/poiseuille_verlet_0.025 --check")
  set_tests_properties(fluid_poiseuille_convergence_verlet PROPERTIES LABELS slow TIMEOUT 3600)

  # Tall column against Martin & Moyce at a/dx = 10, 20, 40 (snapshots every 2 ms for the depth
  # fronts): the tip front's self-convergence shrinks with every refinement and every
  # refinement moves it the same way (what a converging method gives, and what the Richardson
  # estimate needs), and the residual height's discretisation error is small beside its
  # difference from the experiment. The front's distance from the experiment is reported, not
  # bounded: it grows with refinement (docs/fluid.md, tall column), so the experiments' scatter
  # is no bound for it.
  add_test(NAME fluid_dam_break_tall_validation
    COMMAND sh -c "for n in 10 20 40; do dx=$(/usr/bin/python3 -c \"print(0.05715/$n)\"); $<TARGET_FILE:fluid_solver> --case ${PROJECT_SOURCE_DIR}/cases/dam_break_tall.toml --output ${FSI_FLUID_OUT}/tall_$n --force --quiet --set fluid.dx=$dx --set case.t_end=0.25 --set case.output_interval=0.002 || exit 1; done; ${FSI_FLUID_PY} dambreak ${FSI_FLUID_OUT}/tall_10 ${FSI_FLUID_OUT}/tall_20 ${FSI_FLUID_OUT}/tall_40 --check")
  set_tests_properties(fluid_dam_break_tall_validation PROPERTIES LABELS slow TIMEOUT 7200)

  # The paper's square column and sloshing tank, with their figures and --check: both reach
  # their end times with finite probes; the square column keeps every particle out of the walls
  # (deepest beyond a face <= 1 % dx) and its residual height within the model-experiment
  # difference of the tall column (mean |dH| <= 0.035); the sloshing tank needs no wall repair,
  # no shape fallback, and its wave gauge peaks at the frequencies of linear sloshing theory
  # (fluid_validation.py square / sloshing).
  add_test(NAME fluid_dam_break_square
    COMMAND sh -c "$<TARGET_FILE:fluid_solver> --case ${PROJECT_SOURCE_DIR}/cases/dam_break_square.toml --output ${FSI_FLUID_OUT}/square --force --quiet && ${FSI_FLUID_PY} square ${FSI_FLUID_OUT}/square --check")
  set_tests_properties(fluid_dam_break_square PROPERTIES LABELS slow TIMEOUT 3600)
  add_test(NAME fluid_sloshing_tank
    COMMAND sh -c "$<TARGET_FILE:fluid_solver> --case ${PROJECT_SOURCE_DIR}/cases/sloshing_tank.toml --output ${FSI_FLUID_OUT}/sloshing --force --quiet && ${FSI_FLUID_PY} sloshing ${FSI_FLUID_OUT}/sloshing --check")
  set_tests_properties(fluid_sloshing_tank PROPERTIES LABELS slow TIMEOUT 3600)
endif()
