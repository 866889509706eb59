# The replay's other predictors (map heuristic, k-NN, always cruise) and the open-loop companions: no LibTorch; the
# whole command with always cruise in SUMO (labelled sumo).
actseq_test(test_replay_arms SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_replay_arms.cpp DEPS actseq::replay fmt::fmt)
actseq_test(test_replay_open_loop SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_open_loop.cpp DEPS actseq::replay)
actseq_test(test_replay_arms_sumo SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_replay_arms_sumo.cpp
            DEPS actseq::replay nlohmann_json::nlohmann_json LABELS sumo)
target_compile_definitions(test_replay_arms_sumo PRIVATE ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
