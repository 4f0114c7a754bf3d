# coupler: the coupling schemes and the coupler program, plus the fake participants used by
# the tests (fake_fluid, fake_solid). Only this directory and coupling/ see ZeroMQ/protobuf.
file(GLOB FSI_COUPLER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_coupler STATIC ${FSI_COUPLER_SOURCES})
target_include_directories(fsi_coupler PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_coupler
  PUBLIC fsi_coupling fsi_core fsi_project_options
  PRIVATE cppzmq CLI11::CLI11 Threads::Threads fsi_snapshots) # fsi_snapshots: checkpoint files

add_executable(coupler main.cpp)
target_link_libraries(coupler PRIVATE fsi_coupler fsi_project_options)

foreach(fake fake_fluid fake_solid)
  add_executable(${fake} ${fake}.cpp)
  target_link_libraries(${fake} PRIVATE fsi_coupler fsi_project_options)
endforeach()

# fsi_keys: the CURVE key pairs of a secured run over tcp:// (./fsi keys DIR).
add_executable(fsi_keys keys_main.cpp)
target_link_libraries(fsi_keys PRIVATE fsi_coupling fsi_project_options)
