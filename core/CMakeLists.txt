find_package(PNG REQUIRED)  # png.cpp: PNG files without OpenCV's imgcodecs (and the GDAL stack it loads)
actseq_module(core SOURCES src/error.cpp src/atomic_file.cpp src/parse.cpp src/parallel_for.cpp src/message.cpp src/io_paths.cpp
              src/staged_outputs.cpp src/json_sax.cpp src/strict_json.cpp src/folder_lock.cpp src/png.cpp PUBLIC_DEPS fmt::fmt nlohmann_json::nlohmann_json
              PRIVATE_DEPS Threads::Threads PNG::PNG)
