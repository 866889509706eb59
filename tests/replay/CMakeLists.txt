# Tests of actseq::replay: the ego (metrics, controller, a scripted cut-in in SUMO) and the closed loop.
if(NOT TARGET actseq::replay)
  return()
endif()
include(ego_controller.cmake)
include(replay.cmake)
include(arms.cmake)
include(closed_loop_study.cmake)
