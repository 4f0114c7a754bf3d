# The programs of the project: one thin main each, over the libraries (docs/programs.md). The
# dependencies go programs -> adapters -> solver libraries -> core: no solver library links an
# adapter or a program.
#
# Every executable keeps the path in the build tree it had when its main lived in its library's
# folder (RUNTIME_OUTPUT_DIRECTORY per target: BUILD/fluid_solver/fluid_solver,
# BUILD/coupler/coupler, ...), so that scripts/run_case.py, the ./fsi script, the tests and the
# docs find them where they always were.

# fsi_program(NAME FOLDER LIBRARY...): NAME from NAME.cpp, written to BUILD/FOLDER/NAME.
function(fsi_program name folder)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} fsi_project_options)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${folder})
endfunction()

# The solvers: stand-alone, or a participant of a coupled run with --coupler (adapters/).
fsi_program(fluid_solver fluid_solver fsi_fluid_adapter)
fsi_program(solid_solver solid_solver fsi_solid_adapter)

# The coupler, the fake participants of the tests and the CURVE key maker (coupler/). A 3D
# build has no coupler library (its fake participants are planar; top-level CMakeLists.txt).
if(TARGET fsi_coupler)
  fsi_program(coupler coupler fsi_coupler)
  fsi_program(fake_fluid coupler fsi_coupler)
  fsi_program(fake_solid coupler fsi_coupler)
endif()
fsi_program(fsi_keys coupler fsi_coupling)

# The conformance kit (conformance/), two-dimensional like the coupler.
if(TARGET fsi_conformance)
  fsi_program(fsi_conform conformance fsi_conformance)
endif()

# The finite-element solid (fem_solid/), where deal.II was found. Only the shared libraries
# actually used are recorded (the test fem_solid_one_hdf5 checks that exactly one HDF5 is
# loaded).
if(TARGET fsi_fem)
  fsi_program(fem_solid fem_solid fsi_fem)
  target_link_options(fem_solid PRIVATE -Wl,--as-needed)
endif()
