# #23: actseq train over two processes (Gloo, file and TCP rendezvous): the one-process weights, resume, refusals.
if(TARGET actseq-torch)
  actseq_test(test_cli_data_parallel SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_data_parallel.cpp
              DEPS actseq::training LABELS cli)
  add_dependencies(test_cli_data_parallel actseq)
endif()
