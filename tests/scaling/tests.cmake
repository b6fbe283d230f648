# The two-rank scaling check (label scaling): work balance, ghosts and messages asserted in counts; the
# measured speedup and communication share printed.
add_test(NAME scaling_two_ranks_share_the_work
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/scaling.sh $<TARGET_FILE:silodem>)
set_tests_properties(scaling_two_ranks_share_the_work PROPERTIES LABELS scaling PROCESSORS 2 TIMEOUT 600)
