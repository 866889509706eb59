// A plain zip writer for tests that damage LibTorch archives: records stored uncompressed, CRC-32 correct, as
// Python's zipfile would rewrite a weights.pt, so only the damage a test puts in is there.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace actseq::test {

using ZipEntries = std::vector<std::pair<std::string, std::string>>;  // name, content, in archive order

inline std::uint32_t crc32_of(const std::string& bytes) {
  std::uint32_t crc = 0xFFFFFFFFU;
  for (const char c : bytes) {
    crc ^= static_cast<unsigned char>(c);
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1U) ^ (0xEDB88320U & (0U - (crc & 1U)));
  }
  return ~crc;
}

inline std::string write_stored_zip(const ZipEntries& entries) {
  auto put = [](std::string& out, std::uint64_t value, int width) {
    for (int i = 0; i < width; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFFU));
  };
  std::string out;
  std::string directory;
  for (const auto& [name, content] : entries) {
    const std::uint64_t offset = out.size();
    const std::uint32_t crc = crc32_of(content);
    put(out, 0x04034b50, 4);
    put(out, 20, 2);  // version needed
    put(out, 0, 2);   // flags
    put(out, 0, 2);   // stored
    put(out, 0, 4);   // time, date
    put(out, crc, 4);
    put(out, content.size(), 4);
    put(out, content.size(), 4);
    put(out, name.size(), 2);
    put(out, 0, 2);
    out += name;
    out += content;
    put(directory, 0x02014b50, 4);
    put(directory, 20, 2);
    put(directory, 20, 2);
    put(directory, 0, 2);
    put(directory, 0, 2);
    put(directory, 0, 4);
    put(directory, crc, 4);
    put(directory, content.size(), 4);
    put(directory, content.size(), 4);
    put(directory, name.size(), 2);
    put(directory, 0, 2);  // extra
    put(directory, 0, 2);  // comment
    put(directory, 0, 2);  // disk
    put(directory, 0, 2);  // internal attributes
    put(directory, 0, 4);  // external attributes
    put(directory, offset, 4);
    directory += name;
  }
  const std::uint64_t directory_offset = out.size();
  out += directory;
  put(out, 0x06054b50, 4);
  put(out, 0, 4);
  put(out, entries.size(), 2);
  put(out, entries.size(), 2);
  put(out, directory.size(), 4);
  put(out, directory_offset, 4);
  put(out, 0, 2);
  return out;
}

}  // namespace actseq::test

namespace actseq::test {

// `bytes` (a zip archive) with record `name` cut to its first `new_size` bytes in place: the directory's sizes and
// CRC say so, the rest of the old bytes stay as slack. What a damaged or hand-edited weights.pt looks like to a
// zip reader: a well-formed archive whose record is shorter than the tensor the pickle describes. False if the
// archive has no such record.
inline bool shorten_zip_record(std::string& bytes, const std::string& name, std::uint32_t new_size) {
  auto get = [&](std::size_t at, int width) {
    std::uint64_t value = 0;
    for (int i = width - 1; i >= 0; --i) value = (value << 8U) | static_cast<unsigned char>(bytes[at + i]);
    return value;
  };
  auto set = [&](std::size_t at, std::uint64_t value, int width) {
    for (int i = 0; i < width; ++i) bytes[at + i] = static_cast<char>((value >> (8 * i)) & 0xFFU);
  };
  const std::size_t end = bytes.rfind(std::string("PK\x05\x06", 4));
  if (end == std::string::npos) return false;
  std::size_t at = get(end + 16, 4);
  for (std::uint64_t i = 0, count = get(end + 10, 2); i < count; ++i) {
    const std::size_t name_size = get(at + 28, 2);
    const std::size_t next = at + 46 + name_size + get(at + 30, 2) + get(at + 32, 2);
    if (bytes.compare(at + 46, name_size, name) == 0) {
      const std::size_t local = get(at + 42, 4);
      const std::size_t data = local + 30 + get(local + 26, 2) + get(local + 28, 2);
      set(at + 16, crc32_of(bytes.substr(data, new_size)), 4);
      set(at + 20, new_size, 4);
      set(at + 24, new_size, 4);
      return true;
    }
    at = next;
  }
  return false;
}

}  // namespace actseq::test
