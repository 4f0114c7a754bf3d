# fsi_fluid: the ULPH fluid solver library (its program fluid_solver: programs/).
file(GLOB FSI_FLUID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_fluid STATIC ${FSI_FLUID_SOURCES})
target_include_directories(fsi_fluid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_fluid PUBLIC fsi_core fsi_snapshots fsi_project_options)
