# CLI tests run the built `actseq` binary (ACTSEQ_BINARY): build it first.
actseq_test(test_cli SOURCES test_cli_map.cpp test_cli_tracks.cpp DEPS nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(test_cli actseq)
include(${CMAKE_CURRENT_SOURCE_DIR}/dataset.cmake)  # actseq dataset stats | check
include(${CMAKE_CURRENT_SOURCE_DIR}/handover.cmake)  # actseq -> actseq-sim / actseq-torch
include(${CMAKE_CURRENT_SOURCE_DIR}/commands.cmake)  # the command table: rows, binaries, hand-over
include(${CMAKE_CURRENT_SOURCE_DIR}/label.cmake)  # actseq label
if(TARGET actseq::predictor AND TARGET actseq::render)
  include(${CMAKE_CURRENT_SOURCE_DIR}/raster.cmake)  # actseq raster
endif()
if(TARGET actseq::pipeline)
  include(${CMAKE_CURRENT_SOURCE_DIR}/hardening.cmake)  # issue #13: collisions, failed commands, ranges, messages
  include(${CMAKE_CURRENT_SOURCE_DIR}/disk_full.cmake)  # #24: a full or read-only disk named in every error
  include(${CMAKE_CURRENT_SOURCE_DIR}/eval.cmake)  # actseq baseline | eval
  include(${CMAKE_CURRENT_SOURCE_DIR}/torchscript.cmake)  # TorchScript model folders in predict, eval, replay
  include(${CMAKE_CURRENT_SOURCE_DIR}/torch_hardening.cmake)  # #24: training commits, resume checks, ulimit -v
  include(${CMAKE_CURRENT_SOURCE_DIR}/data_parallel.cmake)  # #23: train over several processes (Gloo)
endif()
if(TARGET actseq::studies)
  include(${CMAKE_CURRENT_SOURCE_DIR}/labeler_options.cmake)  # --config/--set of label, check-labeler, dataset build
endif()
