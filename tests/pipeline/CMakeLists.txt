include(dataset_build.cmake)  # its SUMO part is in tests/studies
include(label_recording.cmake)
include(prediction_eval.cmake)
