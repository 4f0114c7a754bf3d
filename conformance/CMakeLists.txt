# fsi_conformance: the kit any solid executable is run against (conformance/README.md); its
# program fsi_conform: programs/.
# It plays the coupler and the fluid over ZeroMQ, so it links cppzmq besides fsi_coupling.
file(GLOB FSI_CONFORMANCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_conformance STATIC ${FSI_CONFORMANCE_SOURCES})
target_include_directories(fsi_conformance PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_conformance
  PUBLIC fsi_coupling fsi_core fsi_project_options
  PRIVATE cppzmq CLI11::CLI11)
