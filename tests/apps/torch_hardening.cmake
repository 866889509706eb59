# #24 through actseq-torch: an epoch's files as one set under injected kills and a full disk (class 3), an address-space limit (class 5).
if(TARGET actseq-torch)
  actseq_test(test_cli_torch_hardening SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_torch_hardening.cpp
              DEPS actseq::data nlohmann_json::nlohmann_json LABELS cli)
  add_dependencies(test_cli_torch_hardening actseq)
endif()
