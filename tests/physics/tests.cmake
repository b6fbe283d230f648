silodem_test(test_physics LABEL physics MPI
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/impact_test.cpp ${CMAKE_CURRENT_LIST_DIR}/friction_test.cpp ${CMAKE_CURRENT_LIST_DIR}/conservation_test.cpp ${CMAKE_CURRENT_LIST_DIR}/settling_test.cpp ${CMAKE_CURRENT_LIST_DIR}/moving_walls_test.cpp
  DEPS silodem_run)
# The hourglass effect: the discharge rate does not depend on the fill height (about a minute).
add_test(NAME physics_discharge_rate_does_not_depend_on_fill_height
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/discharge_test.py $<TARGET_FILE:silodem>)
set_tests_properties(physics_discharge_rate_does_not_depend_on_fill_height PROPERTIES LABELS physics TIMEOUT 900)
# Janssen's law: the saturated wall pressure and the profile of a poured silo whose floor sinks (four
# packings, two at a time, about two and a half minutes).
add_test(NAME physics_janssen_wall_pressure
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/janssen_test.py $<TARGET_FILE:silodem>)
set_tests_properties(physics_janssen_wall_pressure PROPERTIES LABELS physics PROCESSORS 2 TIMEOUT 900)
