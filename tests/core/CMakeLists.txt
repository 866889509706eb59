actseq_test(test_core SOURCES test_error.cpp test_json_sax.cpp test_parse.cpp test_atomic_file.cpp test_parallel_for.cpp
                              test_folder_lock.cpp
            DEPS actseq::core)
# Output/input collisions, special-file outputs, staged outputs, message quoting, strict JSON.
actseq_test(test_core_hardening SOURCES test_hardening.cpp DEPS actseq::core)
# actseq::png read back with libpng's own decoder (no OpenCV in core's tests).
find_package(PNG REQUIRED)
actseq_test(test_core_png SOURCES test_png.cpp DEPS actseq::core PNG::PNG)
