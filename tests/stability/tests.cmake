# Numerical stability: the time-step limit, fast impacts, creep on an incline, a static column (about 15 s in all).
silodem_test(test_stability LABEL physics MPI
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/time_step_limit_test.cpp ${CMAKE_CURRENT_LIST_DIR}/stable_range_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/lost_particles_test.cpp ${CMAKE_CURRENT_LIST_DIR}/seams_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/fast_impact_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/incline_creep_test.cpp ${CMAKE_CURRENT_LIST_DIR}/static_column_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/grazing_test.cpp ${CMAKE_CURRENT_LIST_DIR}/wall_pass_test.cpp
  DEPS silodem_run)
