add_executable(bench_forces bench_forces.cpp)
target_link_libraries(bench_forces PRIVATE loosepack_core benchmark::benchmark)
