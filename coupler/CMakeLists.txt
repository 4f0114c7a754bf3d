# fsi_coupler: the coupling schemes of the coupler program and the fake participants used by
# the tests (their mains coupler, fake_fluid, fake_solid, and fsi_keys: programs/). Only this
# directory and coupling/ see ZeroMQ/protobuf.
file(GLOB FSI_COUPLER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_coupler STATIC ${FSI_COUPLER_SOURCES})
target_include_directories(fsi_coupler PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_coupler
  PUBLIC fsi_coupling fsi_core fsi_project_options
  PRIVATE cppzmq Threads::Threads fsi_snapshots) # fsi_snapshots: checkpoint files
