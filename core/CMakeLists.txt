# fsi_core: particles, kernel, neighbour search, geometry, case files, output, logging.
file(GLOB FSI_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_core STATIC ${FSI_CORE_SOURCES})
target_include_directories(fsi_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(fsi_core SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(fsi_core
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX fsi_project_options
  PRIVATE toml11::toml11 CLI11::CLI11 ${HDF5_C_LIBRARIES})
target_compile_definitions(fsi_core PRIVATE ${HDF5_C_DEFINITIONS})
