actseq_test(test_core SOURCES test_error.cpp test_json_sax.cpp test_parse.cpp test_atomic_file.cpp test_parallel_for.cpp
                              test_folder_lock.cpp
            DEPS actseq::core)
# Output/input collisions, special-file outputs, staged outputs, message quoting, strict JSON.
actseq_test(test_core_hardening SOURCES test_hardening.cpp DEPS actseq::core)
