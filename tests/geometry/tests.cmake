# STL reading (unit).
silodem_test(test_geometry LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/stl_test.cpp
  DEPS silodem_geometry)
