# bench_loads: the pair pass's reads of eight particles' Vec3s, three gathers against eight loads and a
# transpose (core/wide.hpp loadEach), from a column that fits L1, L2 or L3 (docs/benchmarks.md).
# A benchmark, not a test: nothing here is added to ctest.
add_executable(bench_loads ${CMAKE_CURRENT_LIST_DIR}/loads.cpp)
target_compile_options(bench_loads PRIVATE ${SILODEM_WARNINGS} ${SILODEM_ARCH})
target_link_libraries(bench_loads PRIVATE silodem_core benchmark::benchmark)
set_target_properties(bench_loads PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
