# FSI tests (adapters/, cases/dam_break_elastic_plate.toml): the interface physics at library
# level (unit / verification) and real coupled runs of the three programs (integration).
file(GLOB FSI_ADAPTER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/adapters/test_*.cpp)
foreach(test_source ${FSI_ADAPTER_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  fsi_add_gtest(fsi_${test_name} ${test_source} "fsi_fluid_adapter;fsi_solid_adapter" unit)
endforeach()
