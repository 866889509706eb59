# Tests of actseq::predictor (also in the sanitizer build) and, with LibTorch, of actseq::predictor_torch (the
# network, its files and model folder, Network, and the training runs of actseq::training that drive the Trainer).
actseq_test(test_predictor_baselines SOURCES test_ordered_sequences.cpp test_predictions_file.cpp test_baselines.cpp
            test_map_heuristic.cpp DEPS actseq::predictor)
actseq_test(test_predictor_raster SOURCES test_raster.cpp test_batch_loader.cpp test_sampling.cpp DEPS actseq::predictor)
actseq_test(test_predictor_raster_options SOURCES test_raster_options.cpp DEPS actseq::predictor)
target_compile_definitions(test_predictor_raster_options PRIVATE ACTSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
actseq_test(test_predictor_model_config SOURCES test_model_config.cpp DEPS actseq::predictor)
actseq_test(test_predictor_calibration SOURCES test_calibration.cpp DEPS actseq::predictor)
# torchscript.json: a TorchScript model folder's raster specification and output contract (no LibTorch needed)
actseq_test(test_predictor_torchscript_spec SOURCES test_torchscript_spec.cpp DEPS actseq::predictor)
# weights.pt / checkpoint.pt records checked before LibTorch reads them (#24 class 2; no LibTorch needed)
actseq_test(test_predictor_tensor_archive SOURCES test_tensor_archive.cpp DEPS actseq::predictor)
target_compile_definitions(test_predictor_model_config PRIVATE ACTSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET actseq::training)
  # Debian's python3 (with python3-torch) reads weights.pt: not a pyenv/venv one that may lack the package.
  if(EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  actseq_test(test_predictor_torch SOURCES test_action_net.cpp test_model_folder.cpp test_model_hashes.cpp
            test_damaged_tensors.cpp
            DEPS actseq::training)
  target_compile_definitions(test_predictor_torch PRIVATE ACTSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                          PYTHON3_EXECUTABLE="${Python3_EXECUTABLE}")
  # The start-up tuning (core/process_tuning.hpp) changes no prediction and no trained weight.
  actseq_test(test_predictor_process_tuning SOURCES test_process_tuning.cpp DEPS actseq::predictor_torch)
  # TorchScript model folders through Network::load: probabilities, calibration, one-line refusals at load
  actseq_test(test_predictor_torchscript SOURCES test_torchscript.cpp DEPS actseq::predictor_torch)
  # LibTorch's exceptions as one line for the binaries' mains (exit 7, not an internal error)
  actseq_test(test_predictor_torch_errors SOURCES test_torch_errors.cpp DEPS actseq::predictor_torch)
  target_compile_definitions(test_predictor_process_tuning PRIVATE ACTSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
