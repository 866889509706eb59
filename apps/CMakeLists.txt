find_package(CLI11 REQUIRED)
# The command line: one command table (command_table.cpp: group, subcommand, binary, description, registration) read
# by the router and by every binary's main (main_<binary>.cpp over runner.cpp); each cmd_*.cpp is linked into the one
# binary its rows name. `actseq` links neither libsumo nor LibTorch (start-up 0.3 s -> ms): it execv()s actseq-sim,
# actseq-torch or actseq-replay for their commands, found beside itself (handover.cpp). Building actseq builds them.
# A new heavy command = its cmd_*.cpp, a table row, its file on the line of its binary below.
set(actseq_cli_base_deps actseq::core actseq::map actseq::data CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
add_library(actseq_cli_runner STATIC runner.cpp command_table.cpp handover.cpp)
target_include_directories(actseq_cli_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(actseq_cli_runner PUBLIC ${actseq_cli_base_deps} PRIVATE actseq_build_options)

add_executable(actseq main_actseq.cpp cmd_map.cpp cmd_tracks.cpp cmd_dataset.cpp cmd_raster.cpp cmd_label.cpp
                      labeler_options.cpp cmd_dataset_build.cpp dataset_build_args.cpp cmd_eval.cpp eval_args.cpp)
target_link_libraries(actseq PRIVATE actseq_cli_runner actseq::labeler actseq::pipeline actseq::predictor
                                     actseq::render actseq_build_options)

set(ACTSEQ_SIM_BINARY_BUILT false)
set(ACTSEQ_TORCH_BINARY_BUILT false)
set(ACTSEQ_REPLAY_BINARY_BUILT false)
if(TARGET actseq::studies)  # actseq-sim: sim run, check-labeler, export-argoverse, dataset build --sumo
  add_executable(actseq-sim main_sim.cpp cmd_dataset.cpp cmd_sim.cpp cmd_check_labeler.cpp cmd_dataset_build_sumo.cpp
                            dataset_build_args.cpp cmd_export_argoverse.cpp labeler_options.cpp)
  target_link_libraries(actseq-sim PRIVATE actseq_cli_runner actseq::labeler actseq::studies actseq_build_options)
  add_dependencies(actseq actseq-sim)
  set(ACTSEQ_SIM_BINARY_BUILT true)
endif()
if(TARGET actseq::training)  # actseq-torch: train, predict, eval --model (the network, LibTorch)
  add_executable(actseq-torch main_torch.cpp cmd_train.cpp cmd_eval_model.cpp eval_args.cpp cmd_calibrate.cpp)
  target_link_libraries(actseq-torch PRIVATE actseq_cli_runner actseq::training actseq_build_options)
  add_dependencies(actseq actseq-torch)
  set(ACTSEQ_TORCH_BINARY_BUILT true)
endif()
if(TARGET actseq::replay AND TARGET actseq::predictor_torch)  # actseq-replay: replay (SUMO and LibTorch in one process)
  add_executable(actseq-replay main_replay.cpp cmd_replay.cpp ego_options.cpp)
  target_link_libraries(actseq-replay PRIVATE actseq_cli_runner actseq::replay actseq::predictor_torch
                                              actseq_build_options)
  add_dependencies(actseq actseq-replay)
  set(ACTSEQ_REPLAY_BINARY_BUILT true)
endif()
configure_file(built_binaries.hpp.in built_binaries.hpp @ONLY)

# cmake --install: the binaries side by side in <prefix>/bin, where `actseq` finds the heavy ones (handover.cpp).
include(GNUInstallDirs)
foreach(binary actseq actseq-sim actseq-torch actseq-replay)
  if(TARGET ${binary})
    install(TARGETS ${binary} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT binaries)
  endif()
endforeach()
