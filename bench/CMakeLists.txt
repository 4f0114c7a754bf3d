# Benchmarks: one Google Benchmark executable per bench/bench_*.cpp, linked against fsi_core
# and, when they exist, the solver libraries. Built with the project's default (portable)
# Release flags, so the figures are those of the code users run.
file(GLOB FSI_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(bench_source ${FSI_BENCH_SOURCES})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source})
  target_link_libraries(${bench_name} PRIVATE fsi_core benchmark::benchmark
                        benchmark::benchmark_main fsi_project_options)
  foreach(solver_library fsi_fluid fsi_solid)
    if(TARGET ${solver_library})
      target_link_libraries(${bench_name} PRIVATE ${solver_library})
    endif()
  endforeach()
endforeach()
