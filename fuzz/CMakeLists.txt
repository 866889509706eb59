# libFuzzer targets for the readers: each parses arbitrary bytes and must either succeed or throw actseq::Error
# (fuzz_argoverse_csv_pieces: the CSV reader's parallel path must agree with the serial one).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ACTSEQ_FUZZ needs clang (use the 'fuzz' preset)")
endif()
find_package(TBB REQUIRED)  # fuzz_argoverse_csv_pieces runs the CSV reader's parallel path in a 2-thread arena
foreach(target fuzz_sumo_net fuzz_argoverse1_xml fuzz_argoverse2_json fuzz_argoverse_csv fuzz_argoverse_csv_pieces)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE actseq::map actseq::data TBB::tbb actseq_build_options)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# The zip and pickle records of weights.pt / checkpoint.pt, checked before LibTorch reads them (no LibTorch here).
add_executable(fuzz_tensor_archive fuzz_tensor_archive.cpp)
target_link_libraries(fuzz_tensor_archive PRIVATE actseq::predictor actseq_build_options)
target_compile_options(fuzz_tensor_archive PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_tensor_archive PRIVATE -fsanitize=fuzzer)
