# conformance: fsi_conform, the kit any solid executable is run against (conformance/README.md).
# It plays the coupler and the fluid over ZeroMQ, so it links cppzmq besides fsi_coupling.
file(GLOB FSI_CONFORMANCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_conformance STATIC ${FSI_CONFORMANCE_SOURCES})
target_include_directories(fsi_conformance PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_conformance
  PUBLIC fsi_coupling fsi_core fsi_project_options
  PRIVATE cppzmq CLI11::CLI11)

add_executable(fsi_conform main.cpp)
target_link_libraries(fsi_conform PRIVATE fsi_conformance fsi_project_options)
