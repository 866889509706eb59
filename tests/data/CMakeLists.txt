find_package(TBB REQUIRED)  # the CSV reader's parallel path runs in a 2-thread arena
actseq_test(test_data_csv SOURCES test_argoverse_csv.cpp DEPS actseq::data TBB::tbb)
actseq_test(test_data_dataset SOURCES test_dataset_window.cpp test_dataset_shard.cpp test_dataset_folder.cpp test_dataset_stats.cpp test_dataset_scale.cpp test_dataset_signals.cpp DEPS actseq::data)
