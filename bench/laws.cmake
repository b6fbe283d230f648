# bench_laws: cost per particle-step of each contact law on the same settled bed (docs/bench-laws.md).
# A benchmark, not a test: nothing here is added to ctest.
add_executable(bench_laws ${CMAKE_CURRENT_LIST_DIR}/laws.cpp)
target_compile_options(bench_laws PRIVATE ${SILODEM_WARNINGS} ${SILODEM_ARCH})
target_include_directories(bench_laws PRIVATE ${CMAKE_SOURCE_DIR}/tests)  # support/scenes.hpp
target_link_libraries(bench_laws PRIVATE silodem_run benchmark::benchmark)
set_target_properties(bench_laws PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
