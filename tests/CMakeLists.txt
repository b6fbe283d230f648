include(GoogleTest)

# silodem_test(NAME LABEL label SOURCES ... DEPS ... [MPI]): one gtest executable, its tests labelled.
# MPI executables get a main that initialises MPI (singleton when run without mpiexec).
add_library(silodem_test_mpi_main STATIC support/mpi_main.cpp)
target_link_libraries(silodem_test_mpi_main PUBLIC silodem_parallel GTest::gtest)

function(silodem_test name)
  cmake_parse_arguments(T "MPI" "LABEL" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  # GCC 12 reports false "maybe uninitialized" on copies of std::variant scene stages built in tests.
  target_compile_options(${name} PRIVATE ${SILODEM_WARNINGS} ${SILODEM_ARCH} -Wno-maybe-uninitialized)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE SILODEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(T_MPI)
    target_link_libraries(${name} PRIVATE ${T_DEPS} silodem_test_mpi_main)
  else()
    target_link_libraries(${name} PRIVATE ${T_DEPS} GTest::gtest_main)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

# silodem_mpi_test(NAME RANKS n COMMAND exe args...): a test run under mpiexec, label mpi. Root needs
# --allow-run-as-root; --oversubscribe lets 3 ranks run on 2 cores.
function(silodem_mpi_test name)
  cmake_parse_arguments(T "" "RANKS" "COMMAND" ${ARGN})
  add_test(NAME ${name} COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${T_RANKS}
           --allow-run-as-root --oversubscribe ${MPIEXEC_PREFLAGS} ${T_COMMAND})
  set_tests_properties(${name} PROPERTIES LABELS mpi PROCESSORS ${T_RANKS})
endfunction()

file(GLOB test_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake)
set(SILODEM_SKIP_TESTS "" CACHE STRING "Test folders to leave out of the build (a developer's shortcut)")
foreach(list ${test_lists})
  get_filename_component(folder ${list} DIRECTORY)
  get_filename_component(folder ${folder} NAME)
  if(folder IN_LIST SILODEM_SKIP_TESTS)
    continue()
  endif()
  include(${list})
endforeach()
