find_package(benchmark REQUIRED)
file(GLOB FF_BENCH CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(ff_bench ${FF_BENCH})
target_link_libraries(ff_bench PRIVATE ffcore benchmark::benchmark_main)
