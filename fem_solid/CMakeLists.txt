# fem_solid: the finite-element solid (deal.II 9.4, Debian package libdeal.ii-dev), a stand-alone
# solid program and the solid participant of a coupled run (docs/fem_solid.md).
#
# Library fsi_fem (model, case reader, outputs, coupling adapter); its thin program fem_solid:
# programs/.
# deal.II links the OpenMPI HDF5; fsi_fem must therefore never link fsi_snapshots (the serial
# HDF5): two HDF5 libraries in one process corrupt each other's state.
find_package(deal.II 9.4 QUIET HINTS ${DEAL_II_DIR} /usr/share/cmake/deal.II)
if(NOT deal.II_FOUND)
  message(FATAL_ERROR
    "fem_solid needs deal.II >= 9.4 (Debian: apt-get install libdeal.ii-dev; or pass "
    "-DDEAL_II_DIR=<prefix>/share/cmake/deal.II). deal.II was not found: ${deal.II_NOT_FOUND_MESSAGE}")
endif()
if(NOT DEAL_II_WITH_UMFPACK)
  message(FATAL_ERROR "fem_solid needs a deal.II built with UMFPACK (DEAL_II_WITH_UMFPACK)")
endif()

if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG}) # the imported targets deal.ii / deal.ii.g
endif()

# deal.II as an interface target: its headers as SYSTEM (their warnings are not ours), the
# release library (the debug one is 10x slower and checks every index).
add_library(fsi_dealii INTERFACE)
target_include_directories(fsi_dealii SYSTEM INTERFACE ${DEAL_II_INCLUDE_DIRS})
target_link_libraries(fsi_dealii INTERFACE ${DEAL_II_TARGET_RELEASE})

file(GLOB FSI_FEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fsi_fem STATIC ${FSI_FEM_SOURCES})
target_include_directories(fsi_fem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsi_fem PUBLIC fsi_core fsi_coupling fsi_dealii fsi_project_options)
