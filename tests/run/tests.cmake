silodem_test(test_run LABEL physics MPI
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/silo_fill_test.cpp ${CMAKE_CURRENT_LIST_DIR}/wall_force_sums_test.cpp
  DEPS silodem_run)
silodem_test(test_generated_walls LABEL physics MPI
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/generated_walls_test.cpp
  DEPS silodem_run)
# The silo workflow on one rank: source pours, settled run ends, wall stress by height and load maps
# (read back from the output file).
silodem_test(test_workflow LABEL physics MPI
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/pour_test.cpp ${CMAKE_CURRENT_LIST_DIR}/settled_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/wall_stress_test.cpp ${CMAKE_CURRENT_LIST_DIR}/wall_map_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/contact_records_test.cpp ${CMAKE_CURRENT_LIST_DIR}/flow_sensor_test.cpp
  DEPS silodem_run ${HDF5_C_LIBRARIES})
target_include_directories(test_workflow PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(test_workflow PRIVATE ${HDF5_C_DEFINITIONS})
# The sources' radius distributions (drawRadius, internal to the run module).
silodem_test(test_radius LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/radius_test.cpp
  DEPS silodem_run)
# Create stages whose particles overlap existing ones stop the run with an InputError at the stage.
silodem_test(test_overlap LABEL input MPI
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/overlap_test.cpp
  DEPS silodem_run)
# The skin's criterion: when the contact lists are rebuilt (RebuildSchedule).
silodem_test(test_rebuild_schedule LABEL unit MPI
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/rebuild_schedule_test.cpp
  DEPS silodem_run)
