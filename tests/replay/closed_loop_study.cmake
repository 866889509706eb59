# scripts/closed_loop_study.py (issue #21's study runner) through real replays: kill and resume give the same
# summary.json byte for byte, the task list, spec mistakes; and a TorchScript arm equal to the network's (issue #22,
# needs Debian's python3 with torch). Needs actseq-replay (SUMO and LibTorch) and python3 with numpy, scipy, matplotlib.
if(NOT TARGET actseq-replay OR NOT EXISTS /usr/bin/python3)
  return()
endif()
set(actseq_study_test ${CMAKE_CURRENT_LIST_DIR}/test_closed_loop_study.py)
set(actseq_study_env "ACTSEQ_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "ACTSEQ_BINARY=$<TARGET_FILE:actseq>"
                     "OMP_WAIT_POLICY=PASSIVE" "SUMO_HOME=/usr/share/sumo")
add_test(NAME test_closed_loop_study
         COMMAND /usr/bin/python3 ${actseq_study_test} ClosedLoopStudy.test_a_killed_study_resumes_to_the_same_summary
                 ClosedLoopStudy.test_the_task_list ClosedLoopStudy.test_spec_mistakes_are_one_line ReportArithmetic
                 RunnerWithoutReplays)
set_tests_properties(test_closed_loop_study PROPERTIES ENVIRONMENT "${actseq_study_env}" LABELS "python;sumo"
                                                       SKIP_RETURN_CODE 77 TIMEOUT 300)
execute_process(COMMAND /usr/bin/python3 -c "import torch" RESULT_VARIABLE actseq_study_python_torch OUTPUT_QUIET
                ERROR_QUIET)
if(actseq_study_python_torch EQUAL 0)
  add_test(NAME test_closed_loop_study_torchscript
           COMMAND /usr/bin/python3 ${actseq_study_test}
                   ClosedLoopStudy.test_a_torchscript_export_drives_the_ego_as_the_network_does)
  set_tests_properties(test_closed_loop_study_torchscript
                       PROPERTIES ENVIRONMENT "${actseq_study_env}" LABELS "python;sumo" SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
