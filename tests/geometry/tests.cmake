# STL reading, wall areas by height and link-cell binning (unit).
silodem_test(test_geometry LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/stl_test.cpp ${CMAKE_CURRENT_LIST_DIR}/wall_area_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/cell_grid_test.cpp
  DEPS silodem_geometry)
