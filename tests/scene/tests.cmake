# Scene parsing and time-step estimates (unit); one test per class of input error (input).
silodem_test(test_scene LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/parse_test.cpp ${CMAKE_CURRENT_LIST_DIR}/timestep_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/silo_test.cpp ${CMAKE_CURRENT_LIST_DIR}/mesh_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/pour_parse_test.cpp ${CMAKE_CURRENT_LIST_DIR}/run_cost_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/study_findings_test.cpp
  DEPS silodem_scene)
silodem_test(test_scene_input LABEL input
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/errors_test.cpp ${CMAKE_CURRENT_LIST_DIR}/generated_walls_errors_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/pour_errors_test.cpp ${CMAKE_CURRENT_LIST_DIR}/view_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/overlap_errors_test.cpp ${CMAKE_CURRENT_LIST_DIR}/fuzz_regressions_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/motion_test.cpp
  DEPS silodem_scene)
