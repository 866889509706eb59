# Tests of actseq::studies (SUMO): the labeler check, SUMO dataset builds, the Argoverse-layout export.
if(NOT TARGET actseq::studies)
  return()
endif()
include(labeler_check.cmake)
include(dataset_build.cmake)
