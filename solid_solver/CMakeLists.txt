# fsi_solid: NOSB-PD solid library (peridynamic correspondence model), and the stand-alone
# solid_solver program (thin main over the library).
file(GLOB FSI_SOLID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_solid STATIC ${FSI_SOLID_SOURCES})
target_include_directories(fsi_solid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_solid PUBLIC fsi_core fsi_snapshots PRIVATE fsi_project_options)

add_executable(solid_solver main.cpp)
target_link_libraries(solid_solver PRIVATE fsi_solid fsi_project_options)
target_link_libraries(solid_solver PRIVATE fsi_solid_adapter) # --coupler: adapters/
