find_package(CLI11 REQUIRED)
# The CLI is thin: one cmd_*.cpp per command group; groups appear as their modules are built. `actseq` links
# neither libsumo nor LibTorch (start-up 0.3 s -> ms): it execv()s actseq-sim for sim and dataset build --sumo and
# actseq-torch for train, predict and eval --model, found beside itself (handover.cpp). Building actseq builds both.
set(actseq_cli_base_deps actseq::core actseq::map actseq::data CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
set(actseq_cli_sources main.cpp handover.cpp cmd_map.cpp cmd_tracks.cpp cmd_dataset.cpp)
set(actseq_cli_deps ${actseq_cli_base_deps})
set(actseq_cli_defs "")
if(TARGET actseq::labeler AND TARGET actseq::pipeline)  # label --plot draws with pipeline's label plots
  list(APPEND actseq_cli_sources cmd_label.cpp labeler_options.cpp)
  list(APPEND actseq_cli_deps actseq::labeler)
  list(APPEND actseq_cli_defs ACTSEQ_HAVE_LABELER=1)
endif()
if(TARGET actseq::pipeline)  # dataset build from Argoverse files needs no SUMO
  list(APPEND actseq_cli_sources cmd_dataset_build.cpp cmd_eval.cpp)  # eval, baseline: prediction evaluation
  list(APPEND actseq_cli_deps actseq::pipeline)
  list(APPEND actseq_cli_defs ACTSEQ_HAVE_PIPELINE=1)
endif()
if(TARGET actseq::render)
  list(APPEND actseq_cli_deps actseq::render)
endif()
if(TARGET actseq::predictor AND TARGET actseq::render)  # raster: a sample as the network sees it
  list(APPEND actseq_cli_sources cmd_raster.cpp)
  list(APPEND actseq_cli_deps actseq::predictor)
  list(APPEND actseq_cli_defs ACTSEQ_HAVE_RASTER=1)
endif()
add_executable(actseq ${actseq_cli_sources})
target_link_libraries(actseq PRIVATE ${actseq_cli_deps} actseq_build_options)
target_compile_definitions(actseq PRIVATE ${actseq_cli_defs})

if(TARGET actseq::studies)  # actseq-sim: sim run, check-labeler, export-argoverse, dataset build --sumo
  add_executable(actseq-sim main.cpp cmd_dataset.cpp cmd_sim.cpp cmd_check_labeler.cpp cmd_dataset_build.cpp
                            cmd_dataset_build_sumo.cpp labeler_options.cpp)
  target_link_libraries(actseq-sim PRIVATE ${actseq_cli_base_deps} actseq::labeler actseq::studies
                                           actseq_build_options)
  target_compile_definitions(actseq-sim PRIVATE ACTSEQ_CLI_SIM_BINARY=1 ACTSEQ_HAVE_PIPELINE_SIM=1)
  target_compile_definitions(actseq PRIVATE ACTSEQ_HAVE_SIM_BINARY=1)
  add_dependencies(actseq actseq-sim)
endif()
if(TARGET actseq::training)  # actseq-torch: train, predict, eval --model (the network, LibTorch)
  add_executable(actseq-torch main.cpp cmd_train.cpp cmd_eval.cpp)
  target_link_libraries(actseq-torch PRIVATE ${actseq_cli_base_deps} actseq::training actseq_build_options)
  target_compile_definitions(actseq-torch PRIVATE ACTSEQ_CLI_TORCH_BINARY=1 ACTSEQ_HAVE_PIPELINE_TORCH=1)
  target_compile_definitions(actseq PRIVATE ACTSEQ_HAVE_TORCH_BINARY=1)
  add_dependencies(actseq actseq-torch)
endif()
if(TARGET actseq::replay AND TARGET actseq::predictor_torch)  # actseq-replay: replay (SUMO and LibTorch in one process)
  add_executable(actseq-replay main.cpp cmd_replay.cpp ego_options.cpp)
  target_link_libraries(actseq-replay PRIVATE ${actseq_cli_base_deps} actseq::replay actseq::predictor_torch
                                              actseq_build_options)
  target_compile_definitions(actseq-replay PRIVATE ACTSEQ_CLI_REPLAY_BINARY=1)
  target_compile_definitions(actseq PRIVATE ACTSEQ_HAVE_REPLAY_BINARY=1)
  add_dependencies(actseq actseq-replay)
endif()
