find_package(benchmark REQUIRED)
add_executable(vsaopt_bench bench_simulation.cpp bench_pmp.cpp bench_sto.cpp bench_collocation.cpp
                            bench_arm.cpp)
target_link_libraries(vsaopt_bench PRIVATE vsaopt benchmark::benchmark_main)
target_compile_definitions(vsaopt_bench PRIVATE VSAOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
