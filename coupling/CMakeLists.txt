# fsi_coupling: the participant side of the coupling protocol (messages, transport, the coupled
# time loop). ZeroMQ and protobuf are PRIVATE: solvers never see them. It links nothing else of
# the project but fsi_base (standard library and Eigen headers), so an outside code -- a
# structural engineer's FEM solid -- links it without the project's core (docs/coupling.md).
file(GLOB FSI_COUPLING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_coupling STATIC ${FSI_COUPLING_SOURCES})
target_include_directories(fsi_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_coupling
  PUBLIC fsi_base
  PRIVATE fsi_project_options fsi_proto cppzmq)
