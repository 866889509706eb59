actseq_test(test_core SOURCES test_parse.cpp test_atomic_file.cpp DEPS actseq::core)
