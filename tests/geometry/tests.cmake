# STL reading and wall areas by height (unit).
silodem_test(test_geometry LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/stl_test.cpp ${CMAKE_CURRENT_LIST_DIR}/wall_area_test.cpp
  DEPS silodem_geometry)
