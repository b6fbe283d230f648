# The silodem program itself, run as a user would (label input: exit codes, messages, untouched output).
silodem_test(test_cli LABEL input SOURCES ${CMAKE_CURRENT_LIST_DIR}/cli_test.cpp DEPS ${HDF5_C_LIBRARIES} MPI::MPI_C)
target_include_directories(test_cli PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(test_cli PRIVATE SILODEM_BINARY="$<TARGET_FILE:silodem>" ${HDF5_C_DEFINITIONS})
add_dependencies(test_cli silodem)
# The program's allocation of large arrays (src/app/allocation.cpp, linked into silodem alone).
silodem_test(test_allocation LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/allocation_test.cpp
             ${CMAKE_SOURCE_DIR}/src/app/allocation.cpp DEPS silodem_core)
