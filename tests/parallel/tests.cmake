# parallel/: the decomposition's plan, migration and the halo, checked against brute force over the
# global particle set. The same executable runs on 1 rank (label unit: the 1-rank case of the same
# path, sending to no one) and under mpiexec on 2 and 3 ranks (label mpi).
silodem_test(parallel_test LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/parallel_test.cpp DEPS silodem_parallel MPI)
foreach(ranks 2 3)
  silodem_mpi_test(parallel_mpi_${ranks} RANKS ${ranks} COMMAND $<TARGET_FILE:parallel_test>)
endforeach()
