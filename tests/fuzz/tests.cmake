# The scene parser under libFuzzer with AddressSanitizer and UndefinedBehaviorSanitizer (label input):
# run-fuzzer.sh builds it with Debian's clang (not this build's compiler) into build/fuzz, seeds the
# corpus from the repository's scene files and fuzzes for 45 s (about 50 000 inputs; the whole test,
# clang build included, stays under 2.5 minutes); a finding fails the test and prints its reproducer.
find_program(SILODEM_FUZZ_CLANGXX NAMES clang++ clang++-14)
if(SILODEM_FUZZ_CLANGXX)
  execute_process(COMMAND ${SILODEM_FUZZ_CLANGXX} -print-runtime-dir
                  OUTPUT_VARIABLE silodem_fuzz_runtime_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  find_file(SILODEM_FUZZ_RUNTIME NAMES libclang_rt.fuzzer-x86_64.a libclang_rt.fuzzer.a
            PATHS ${silodem_fuzz_runtime_dir} NO_DEFAULT_PATH)
endif()
if(NOT SILODEM_FUZZ_CLANGXX OR NOT SILODEM_FUZZ_RUNTIME)
  message(FATAL_ERROR "silodem: missing dependency for tests/fuzz (clang++ with libFuzzer); install the Debian "
                      "packages 'clang' and 'libclang-rt-14-dev' (tools/install-deps does)")
endif()
add_test(NAME input_scene_parser_fuzz
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/run-fuzzer.sh ${CMAKE_BINARY_DIR}/fuzz 45)
set_tests_properties(input_scene_parser_fuzz PROPERTIES LABELS input TIMEOUT 600 PROCESSORS 2
                     ENVIRONMENT "SILODEM_FUZZ_CXX=${SILODEM_FUZZ_CLANGXX}")
