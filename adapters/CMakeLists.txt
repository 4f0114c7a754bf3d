# Coupling adapters: each solver library wrapped as an fsi::coupling::SolverAdapter, so that
# fluid_solver / solid_solver take part in a coupled run when given --coupler (docs/fsi.md).
add_library(fsi_fluid_adapter STATIC src/fluid_adapter.cpp)
target_include_directories(fsi_fluid_adapter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_fluid_adapter PUBLIC fsi_fluid fsi_coupling PRIVATE fsi_project_options)

add_library(fsi_solid_adapter STATIC src/solid_adapter.cpp)
target_include_directories(fsi_solid_adapter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_solid_adapter PUBLIC fsi_solid fsi_coupling PRIVATE fsi_project_options)
