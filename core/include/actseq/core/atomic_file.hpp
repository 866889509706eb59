// Atomic file writes (temp file + rename): a killed run never leaves a half-written file.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace actseq {

// Stream to `<path>.tmp.<pid>`; commit() flushes and renames over `path`. Destroyed without commit: temp removed.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path path, bool binary = false);
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  ~AtomicFileWriter();

  std::ofstream& stream() { return out_; }
  void commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

// Whole-file helpers built on AtomicFileWriter / ifstream; throw IoError naming the path.
void write_file_atomically(const std::filesystem::path& path, std::string_view contents);
std::string read_file(const std::filesystem::path& path);

}  // namespace actseq
