if(TARGET actseq::pipeline)
  include(labeler_check.cmake)
  include(dataset_build.cmake)
endif()
