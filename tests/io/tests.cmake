# OutputFile: written collectively, read back with the HDF5 C API. The same executable runs on 1 rank
# (label unit) and under mpiexec on 2 and 3 ranks (label mpi); every test is written for any rank count.
silodem_test(io_output_test LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/output_test.cpp DEPS silodem_io MPI)
# The tests read the files back themselves; silodem_io keeps HDF5 private.
target_include_directories(io_output_test PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(io_output_test PRIVATE ${HDF5_C_DEFINITIONS})
target_link_libraries(io_output_test PRIVATE ${HDF5_C_LIBRARIES})
foreach(ranks 2 3)
  silodem_mpi_test(io_output_mpi_${ranks} RANKS ${ranks} COMMAND $<TARGET_FILE:io_output_test>)
  set_tests_properties(io_output_mpi_${ranks} PROPERTIES TIMEOUT 300)
endforeach()
# writeXdmf against a real output file (label unit, one rank: the XDMF file is written by one rank).
silodem_test(io_xdmf_test LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/xdmf_test.cpp DEPS silodem_io MPI)
target_include_directories(io_xdmf_test PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(io_xdmf_test PRIVATE ${HDF5_C_DEFINITIONS})
target_link_libraries(io_xdmf_test PRIVATE ${HDF5_C_LIBRARIES})
# Checkpoint files on 1 rank (unit) and 2 ranks (mpi).
silodem_test(io_checkpoint_test LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/checkpoint_test.cpp DEPS silodem_io MPI)
target_include_directories(io_checkpoint_test PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(io_checkpoint_test PRIVATE ${HDF5_C_DEFINITIONS})
target_link_libraries(io_checkpoint_test PRIVATE ${HDF5_C_LIBRARIES})
silodem_mpi_test(io_checkpoint_mpi_2 RANKS 2 COMMAND $<TARGET_FILE:io_checkpoint_test>)
# The XDMF file in a real ParaView (pvpython under xvfb-run; tools/install-deps installs them): points,
# radii and vertex cells at every time against the HDF5 file, and the default view not empty.
add_test(NAME paraview_opens_the_run COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/paraview_test.py $<TARGET_FILE:silodem>)
set_tests_properties(paraview_opens_the_run PROPERTIES LABELS paraview TIMEOUT 600)
