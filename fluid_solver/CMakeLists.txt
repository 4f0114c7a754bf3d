# fsi_fluid: the ULPH fluid solver library; fluid_solver: its thin command-line program.
file(GLOB FSI_FLUID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_fluid STATIC ${FSI_FLUID_SOURCES})
target_include_directories(fsi_fluid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_fluid PUBLIC fsi_core fsi_snapshots fsi_project_options)

add_executable(fluid_solver main.cpp)
target_link_libraries(fluid_solver PRIVATE fsi_fluid fsi_project_options)
target_link_libraries(fluid_solver PRIVATE fsi_fluid_adapter) # --coupler: adapters/
