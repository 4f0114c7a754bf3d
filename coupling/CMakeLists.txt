# fsi_coupling: the participant side of the coupling protocol, linked by the solvers'
# coupling adapters. ZeroMQ and protobuf are PRIVATE: solvers never see them.
file(GLOB FSI_COUPLING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_coupling STATIC ${FSI_COUPLING_SOURCES})
target_include_directories(fsi_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_coupling
  PUBLIC fsi_core fsi_project_options
  PRIVATE fsi_proto cppzmq)
