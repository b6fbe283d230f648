silodem_test(test_contact LABEL unit MPI
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/contact_lists_test.cpp ${CMAKE_CURRENT_LIST_DIR}/mixture_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/pair_forces_test.cpp
  DEPS silodem_run)
