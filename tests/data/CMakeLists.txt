actseq_test(test_data_csv SOURCES test_argoverse_csv.cpp DEPS actseq::data)
