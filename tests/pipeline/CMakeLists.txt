if(TARGET actseq::pipeline)
  include(labeler_check.cmake)
endif()
