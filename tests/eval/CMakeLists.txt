# Debian's python3 (with python3-sklearn), not a pyenv/venv one that may lack the packages.
if(EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
actseq_test(test_eval_metrics SOURCES test_metrics.cpp DEPS actseq::eval)
actseq_test(test_eval_label_scores SOURCES test_label_scores.cpp DEPS actseq::eval)
# average precision is cross-checked against scikit-learn (Debian's python3-sklearn)
target_compile_definitions(test_eval_metrics PRIVATE PYTHON3_EXECUTABLE="${Python3_EXECUTABLE}")
# probability scores: the precision-recall curve and calibration bins are cross-checked against scikit-learn
actseq_test(test_eval_prediction_metrics SOURCES test_prediction_metrics.cpp DEPS actseq::eval fmt::fmt)
target_compile_definitions(test_eval_prediction_metrics PRIVATE PYTHON3_EXECUTABLE="${Python3_EXECUTABLE}")
# the spread over vehicles (bootstrap): weighted AP against score_steps, vehicles vs samples, seeds
actseq_test(test_eval_bootstrap SOURCES test_bootstrap.cpp DEPS actseq::eval)
