silodem_test(test_physics LABEL physics MPI
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/impact_test.cpp ${CMAKE_CURRENT_LIST_DIR}/friction_test.cpp ${CMAKE_CURRENT_LIST_DIR}/conservation_test.cpp ${CMAKE_CURRENT_LIST_DIR}/settling_test.cpp
  DEPS silodem_run)
