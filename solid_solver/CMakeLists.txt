# fsi_solid: NOSB-PD solid library (peridynamic correspondence model); its program
# solid_solver: programs/.
file(GLOB FSI_SOLID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_solid STATIC ${FSI_SOLID_SOURCES})
target_include_directories(fsi_solid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_solid PUBLIC fsi_core fsi_snapshots PRIVATE fsi_project_options)
