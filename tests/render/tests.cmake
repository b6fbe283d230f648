# The software renderer: projection, rasterising, depth compositing, colours, PNG (unit).
silodem_test(test_render LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/render_test.cpp DEPS silodem_render MPI)
