# The same answer on any number of ranks: each scene runs on 1 rank and on 2 or 3 (oversubscribed),
# and the output files must agree bit for bit (tests/mpi/run-and-compare.sh, tools/compare-runs).
foreach(ranks 2 3)
  add_test(NAME mpi_pour_same_answer_${ranks}
           COMMAND ${CMAKE_CURRENT_LIST_DIR}/run-and-compare.sh $<TARGET_FILE:silodem> pour.toml ${ranks})
  set_tests_properties(mpi_pour_same_answer_${ranks} PROPERTIES LABELS mpi PROCESSORS ${ranks} TIMEOUT 600)
endforeach()
add_test(NAME mpi_sliding_contact_migrates_with_history
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/run-and-compare.sh $<TARGET_FILE:silodem> sliding.toml 2 migrated)
add_test(NAME mpi_rebalance_after_the_column_falls
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/run-and-compare.sh $<TARGET_FILE:silodem> rebalance.toml 2 rebalanced)
set_tests_properties(mpi_sliding_contact_migrates_with_history mpi_rebalance_after_the_column_falls
                     PROPERTIES LABELS mpi PROCESSORS 2 TIMEOUT 600)
add_test(NAME mpi_more_ranks_than_blocks
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/run-and-compare.sh $<TARGET_FILE:silodem> tiny.toml 3)
set_tests_properties(mpi_more_ranks_than_blocks PROPERTIES LABELS mpi PROCESSORS 3 TIMEOUT 600)
add_test(NAME mpi_restart_is_bitwise_the_same
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/restart.sh $<TARGET_FILE:silodem> restart.toml)
set_tests_properties(mpi_restart_is_bitwise_the_same PROPERTIES LABELS mpi PROCESSORS 3 TIMEOUT 900)
# A source pouring into a silo, wall stress by height, the outlet opened: the same bits on 1 and 3 ranks.
add_test(NAME mpi_silo_pour_and_discharge_same_answer_3
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/run-and-compare.sh $<TARGET_FILE:silodem> restart.toml 3)
set_tests_properties(mpi_silo_pour_and_discharge_same_answer_3 PROPERTIES LABELS mpi PROCESSORS 3 TIMEOUT 600)
# Pictures drawn during a run and from its file: the same bytes on 1, 2 and 3 ranks.
add_test(NAME mpi_silo_picture_same_on_1_2_3_ranks
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/picture.sh $<TARGET_FILE:silodem> silo-picture.toml)
set_tests_properties(mpi_silo_picture_same_on_1_2_3_ranks PROPERTIES LABELS mpi PROCESSORS 3 TIMEOUT 600)
# A dense bed sliding down a tilted floor across the cut between the two ranks' domains: its contacts
# move across the boundary with their springs; the same bits as on 1 rank.
add_test(NAME mpi_dense_bed_slides_across_the_rank_boundary
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/run-and-compare.sh $<TARGET_FILE:silodem> dense-sliding.toml 2 migrated)
set_tests_properties(mpi_dense_bed_slides_across_the_rank_boundary PROPERTIES LABELS mpi PROCESSORS 2 TIMEOUT 600)
# Rolling resistance between the bodies (epsd) keeps a rolling spring per contact: it must cross the rank
# boundary and a restart with the tangential spring, the same bits as on 1 rank and uninterrupted.
set(epsd --set "contact[0].rolling_friction=0.1" --set "contact[0].rolling_model=\"epsd\"")
add_test(NAME mpi_dense_bed_with_rolling_springs_slides_across_the_rank_boundary
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/run-and-compare.sh $<TARGET_FILE:silodem> dense-sliding.toml 2 migrated ${epsd}
                 --set "contact[1].rolling_friction=0.1" --set "contact[1].rolling_model=\"epsd\"")
set_tests_properties(mpi_dense_bed_with_rolling_springs_slides_across_the_rank_boundary
                     PROPERTIES LABELS mpi PROCESSORS 2 TIMEOUT 600)
add_test(NAME mpi_restart_with_rolling_springs_is_bitwise_the_same
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/restart.sh $<TARGET_FILE:silodem> restart.toml ${epsd})
set_tests_properties(mpi_restart_with_rolling_springs_is_bitwise_the_same PROPERTIES LABELS mpi PROCESSORS 3 TIMEOUT 900)
# Moving walls (a servo lid, a turning paddle, a floor lowered by a table): the same bits on 1, 2 and 3
# ranks, and after restarts on other rank counts.
foreach(ranks 2 3)
  add_test(NAME mpi_moving_walls_same_answer_${ranks}
           COMMAND ${CMAKE_CURRENT_LIST_DIR}/run-and-compare.sh $<TARGET_FILE:silodem> moving.toml ${ranks})
  set_tests_properties(mpi_moving_walls_same_answer_${ranks} PROPERTIES LABELS mpi PROCESSORS ${ranks} TIMEOUT 600)
endforeach()
add_test(NAME mpi_moving_walls_restart_is_bitwise_the_same
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/restart.sh $<TARGET_FILE:silodem> moving.toml)
set_tests_properties(mpi_moving_walls_restart_is_bitwise_the_same PROPERTIES LABELS mpi PROCESSORS 3 TIMEOUT 900)
