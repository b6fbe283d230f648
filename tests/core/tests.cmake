silodem_test(test_core LABEL unit
             SOURCES ${CMAKE_CURRENT_LIST_DIR}/exact_sum_test.cpp ${CMAKE_CURRENT_LIST_DIR}/store_test.cpp
                     ${CMAKE_CURRENT_LIST_DIR}/leapfrog_test.cpp ${CMAKE_CURRENT_LIST_DIR}/wide_test.cpp
             DEPS silodem_core)
