# sim: SUMO ground truth. libsumo sits behind the Simulator interface (libsumo_simulator.cpp is the only file that
# includes its headers); the recorder, noise model, scenario builder and run outputs only see the interface.
if(NOT ACTSEQ_WITH_SUMO)
  return()
endif()
find_library(ACTSEQ_SUMOCPP_LIBRARY NAMES sumocpp)
find_path(ACTSEQ_LIBSUMO_INCLUDE_DIR NAMES libsumo/libsumo.h)
if(NOT ACTSEQ_SUMOCPP_LIBRARY OR NOT ACTSEQ_LIBSUMO_INCLUDE_DIR)
  message(WARNING "libsumo (libsumocpp.so, libsumo/libsumo.h) not found: sim module and `actseq sim` disabled. "
                  "Install the Debian packages sumo and sumo-tools, or configure with -DACTSEQ_WITH_SUMO=OFF.")
  return()
endif()
add_library(sumocpp UNKNOWN IMPORTED)
set_target_properties(sumocpp PROPERTIES IMPORTED_LOCATION ${ACTSEQ_SUMOCPP_LIBRARY}
                                         INTERFACE_INCLUDE_DIRECTORIES ${ACTSEQ_LIBSUMO_INCLUDE_DIR})

actseq_module(sim
  SOURCES src/simulator.cpp src/libsumo_simulator.cpp src/fake_simulator.cpp src/ground_truth.cpp src/noise.cpp
          src/noise_json.cpp src/scenario.cpp src/external_tool.cpp src/scenario_build.cpp src/run.cpp src/run_outputs.cpp
          src/driver_behaviour.cpp src/child_process.cpp src/run_folder.cpp src/run_batch.cpp src/online_recording.cpp
          src/signal_recorder.cpp
          src/layout_recipe.cpp src/layout_generator.cpp
  PUBLIC_DEPS actseq::core actseq::map actseq::data
  PRIVATE_DEPS sumocpp fmt::fmt nlohmann_json::nlohmann_json)
# Where SUMO's data (schemas, tools/randomTrips.py) lives when SUMO_HOME is not set.
find_path(ACTSEQ_SUMO_HOME NAMES tools/randomTrips.py PATHS /usr/share/sumo /usr/local/share/sumo NO_DEFAULT_PATH)
if(NOT ACTSEQ_SUMO_HOME)
  set(ACTSEQ_SUMO_HOME /usr/share/sumo)
endif()
target_compile_definitions(actseq_sim PRIVATE ACTSEQ_DEFAULT_SUMO_HOME="${ACTSEQ_SUMO_HOME}")
