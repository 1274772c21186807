# Google Benchmark kernels: bench/kernels/*.cpp -> tomodem_bench.
find_package(benchmark QUIET)
file(GLOB kernel_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cpp)
if(benchmark_FOUND AND kernel_sources)
  add_executable(tomodem_bench ${kernel_sources})
  target_link_libraries(tomodem_bench PRIVATE tomodem_all benchmark::benchmark benchmark::benchmark_main)
endif()
