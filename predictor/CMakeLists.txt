# Two targets (DESIGN.md "Layout"): actseq::predictor (rasterizer, batch loader, k-NN, ordered-sequence decoding,
# predictions file; no LibTorch, so the sanitizer build covers it) and actseq::predictor_torch (the network's whole
# life: the model folder, Network::load + predict, the Trainer; the only target that includes <torch/torch.h>, and
# only in its .cpp files and action_net.hpp / model_files.hpp).
set(actseq_predictor_sources
  src/raster.cpp src/batch_loader.cpp src/sampling.cpp  # h-raster: rasterizer, map cache, loader, sampling
  src/ordered_sequences.cpp src/predictions.cpp src/baselines.cpp  # h-eval: decoding, predictions file, baselines
  src/map_heuristic.cpp
  src/model_config.cpp
  src/calibration.cpp  # h-calib: temperature + class bias, fitted on validation logits
  src/torchscript_spec.cpp  # h-tscript: a TorchScript model folder's raster specification and output contract
  src/tensor_archive.cpp  # checks weights.pt / checkpoint.pt records before LibTorch reads them
)
actseq_module(predictor
  SOURCES ${actseq_predictor_sources}
  PUBLIC_DEPS actseq::core actseq::map actseq::data
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)

if(ACTSEQ_WITH_TORCH)
  set(actseq_predictor_torch_sources
    src/action_net.cpp
    src/model_files.cpp
    src/model_folder.cpp
    src/network.cpp
    src/trainer.cpp
    src/torch_errors.cpp
    src/process_group.cpp  # h-gloo: data-parallel training's ranks over c10d's Gloo process group
  )
  # c10d's ProcessGroupGloo.hpp needs Gloo's headers (Debian libgloo-dev) and USE_C10D_GLOO; without them a run over
  # several processes is refused at its start.
  find_path(ACTSEQ_GLOO_INCLUDE_DIR gloo/rendezvous/store.h)
  if(ACTSEQ_GLOO_INCLUDE_DIR)
    list(APPEND actseq_predictor_torch_sources src/process_group_gloo.cpp)
    set_source_files_properties(src/process_group_gloo.cpp PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO)
  else()
    message(STATUS "actseq: no Gloo headers (libgloo-dev): training runs in one process only")
    list(APPEND actseq_predictor_torch_sources src/process_group_no_gloo.cpp)
  endif()
  if(actseq_predictor_torch_sources)
    actseq_module(predictor_torch
      SOURCES ${actseq_predictor_torch_sources}
      PUBLIC_DEPS actseq::predictor ${TORCH_LIBRARIES}
      PRIVATE_DEPS actseq::eval fmt::fmt nlohmann_json::nlohmann_json)  # eval: the validation's AP
  endif()
endif()
