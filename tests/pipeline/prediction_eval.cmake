# actseq eval's pipeline (no SUMO): predictions against the dataset they claim, both truths, hand-made sequences.
actseq_test(test_pipeline_prediction_eval SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_prediction_eval.cpp
            DEPS actseq::pipeline nlohmann_json::nlohmann_json)
