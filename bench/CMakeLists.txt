find_package(benchmark REQUIRED)

add_library(actseq_bench_support STATIC synthetic_av2_map.cpp)
target_include_directories(actseq_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(actseq_bench_support PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE actseq_build_options)

add_executable(bench_map bench_map.cpp)
target_link_libraries(bench_map PRIVATE actseq::map actseq_bench_support benchmark::benchmark actseq_build_options)

# SUMO harness throughput (forks one process per simulation: libsumo is a singleton).
if(TARGET actseq::sim)
  add_executable(bench_sim bench_sim.cpp)
  target_link_libraries(bench_sim PRIVATE actseq::sim fmt::fmt actseq_build_options)
  target_compile_definitions(bench_sim PRIVATE ACTSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Dataset build throughput (Argoverse layout end to end; the SUMO build is timed by bench_dataset.sh).
if(TARGET actseq::pipeline)
  add_executable(bench_dataset bench_dataset.cpp)
  target_link_libraries(bench_dataset PRIVATE actseq::pipeline fmt::fmt actseq_build_options)
endif()

# Labeler throughput end to end on SUMO windows (bench/make_labeler_bench_data.sh makes the input).
if(TARGET actseq::labeler)
  find_package(TBB REQUIRED)
  add_executable(bench_labeler bench_labeler.cpp)
  target_link_libraries(bench_labeler PRIVATE actseq::labeler fmt::fmt TBB::tbb actseq_build_options)
endif()

# Rasterizer and batch loader throughput on a dataset folder (--dataset=DIR or ACTSEQ_BENCH_DATASET; skipped without).
if(TARGET actseq::predictor)
  add_executable(bench_raster bench_raster.cpp)
  target_link_libraries(bench_raster PRIVATE actseq::predictor benchmark::benchmark actseq_build_options)
endif()

# The step-7 spike: training and inference speed of candidate networks on this CPU (results/predictor_spike.md).
if(TARGET actseq::predictor_torch)
  add_executable(spike_predictor spike_predictor.cpp)
  target_link_libraries(spike_predictor PRIVATE actseq::predictor_torch fmt::fmt actseq_build_options)
endif()

# Whole-scene inference: 50 vehicles' rasters + one forward pass of a trained model (results/bench_predictor.md).
if(TARGET actseq::predictor_torch)
  add_executable(bench_predictor_scene bench_predictor_scene.cpp)
  target_link_libraries(bench_predictor_scene PRIVATE actseq::predictor_torch fmt::fmt actseq_build_options)
endif()
