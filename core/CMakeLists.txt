# fsi_base: the spatial dimension and vector types, the error types, log lines, the exit
# codes of every program (core::run_program, program.hpp), the time loop and the ipc://
# endpoint check. Standard
# library and Eigen headers only (nothing to link), so that fsi_coupling -- the library an
# outside solver links to speak the protocol -- needs nothing else of the project.
add_library(fsi_base STATIC base/src/log.cpp base/src/program.cpp base/src/time_loop.cpp
                     base/src/endpoint.cpp)
target_include_directories(fsi_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/base/include)
target_link_libraries(fsi_base PUBLIC Eigen3::Eigen PRIVATE fsi_project_options)
target_compile_definitions(fsi_base PUBLIC FSI_DIM=${FSI_DIM})

# fsi_core: particles, kernel, neighbour search, geometry, case files, probe output. No HDF5:
# a program that links another HDF5 (the deal.II solid links the MPI one) can use it.
file(GLOB FSI_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM FSI_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/snapshot_writer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/checkpoint_file.cpp)
add_library(fsi_core STATIC ${FSI_CORE_SOURCES})
target_include_directories(fsi_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_core
  PUBLIC fsi_base Eigen3::Eigen OpenMP::OpenMP_CXX fsi_project_options
  PRIVATE toml11::toml11 CLI11::CLI11)

# fsi_snapshots: the HDF5/XDMF particle snapshot writer (core::SnapshotWriter, output.hpp),
# linked against Debian's serial HDF5.
add_library(fsi_snapshots STATIC src/snapshot_writer.cpp src/checkpoint_file.cpp)
target_include_directories(fsi_snapshots SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(fsi_snapshots PUBLIC fsi_core PRIVATE fsi_project_options ${HDF5_C_LIBRARIES})
target_compile_definitions(fsi_snapshots PRIVATE ${HDF5_C_DEFINITIONS})
