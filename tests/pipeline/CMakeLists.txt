if(TARGET actseq::pipeline_sim)
  include(labeler_check.cmake)
endif()
if(TARGET actseq::pipeline)
  include(dataset_build.cmake)  # its SUMO part only with actseq::pipeline_sim
  include(label_recording.cmake)
  include(prediction_eval.cmake)
  include(ego_controller.cmake)  # its controller and SUMO parts only with actseq::pipeline_sim
endif()
if(TARGET actseq::pipeline_replay)
  include(replay.cmake)
endif()
