# The analysis tools (tools/plot-janssen, tools/plot-discharge and the ones below) on synthetic output files with known
# answers. Debian's python3 is the one with numpy, h5py and matplotlib.
foreach(tool janssen discharge)
  add_test(NAME tools_plot_${tool} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/plot_tools_test.py -k ${tool})
  set_tests_properties(tools_plot_${tool} PROPERTIES LABELS unit TIMEOUT 60)
endforeach()
# tools/plot-wall-loads on a synthetic file with load maps of known values.
add_test(NAME tools_plot_wall_loads COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/wall_loads_test.py)
set_tests_properties(tools_plot_wall_loads PROPERTIES LABELS unit TIMEOUT 60)
# tools/plot-design-code: EN 1991-4's hopper formulas against their defining properties, and the tool on a
# synthetic Janssen profile.
add_test(NAME tools_plot_design_code COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/design_code_test.py)
set_tests_properties(tools_plot_design_code PROPERTIES LABELS unit TIMEOUT 60)
# tools/hopper-study's measurements on a synthetic file of known rate, pressures and flow pattern.
add_test(NAME tools_hopper_study COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/hopper_study_test.py)
set_tests_properties(tools_hopper_study PROPERTIES LABELS unit TIMEOUT 60)
# tools/study's noise half-widths, "within noise" and the order fitted only over resolved settings.
add_test(NAME tools_study COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/study_test.py)
set_tests_properties(tools_study PROPERTIES LABELS unit TIMEOUT 60)
