actseq_module(core SOURCES src/error.cpp src/atomic_file.cpp src/parse.cpp src/parallel_for.cpp src/message.cpp src/io_paths.cpp
              src/staged_outputs.cpp src/file_set.cpp src/json_sax.cpp src/strict_json.cpp src/folder_lock.cpp src/process_tuning.cpp PUBLIC_DEPS fmt::fmt nlohmann_json::nlohmann_json
              PRIVATE_DEPS Threads::Threads ${CMAKE_DL_LIBS})  # dl: process_tuning looks OpenBLAS up
