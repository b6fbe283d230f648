silodem_test(test_run LABEL physics MPI
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/silo_fill_test.cpp
  DEPS silodem_run)
silodem_test(test_generated_walls LABEL physics MPI
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/generated_walls_test.cpp
  DEPS silodem_run)
