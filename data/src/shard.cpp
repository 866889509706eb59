#include "actseq/data/shard.hpp"

#include <fmt/format.h>

#include <array>
#include <cerrno>
#include <fstream>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "binary_io.hpp"

namespace actseq::data {

namespace {

constexpr std::string_view kMagic = "ACTSHARD";
constexpr std::size_t kFooterBytes = 24;      // sample_count, excluded offset, checksum
constexpr std::size_t kChunkBytes = 1 << 20;  // verification reads this much at a time
// A record longer than this is corruption, not data (a sample with thousands of agents is ~1 MB).
constexpr std::uint32_t kMaxRecordBytes = 64u << 20;

std::ifstream open_for_reading(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open shard " + path.string());
  return in;
}

std::string read_exactly(std::ifstream& in, std::uint64_t offset, std::size_t size, const std::filesystem::path& path) {
  std::string bytes(size, '\0');
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::size_t>(in.gcount()) != size)
    throw InputError(path.string(), std::nullopt,
                     fmt::format("truncated: cannot read {} bytes at offset {}", size, offset));
  return bytes;
}

struct Header {
  std::uint32_t unit = 0;
  std::string split;
  std::uint64_t records_begin = 0;
};

// Magic and version first: a file of another format version must say so, whatever its checksum.
Header read_header(std::ifstream& in, std::uint64_t file_size, const std::filesystem::path& path) {
  const std::string source = path.string();
  if (file_size < kMagic.size() + 4) throw InputError(source, std::nullopt, "not an actseq shard (file too short)");
  const std::string start = read_exactly(in, 0, std::min<std::uint64_t>(file_size, 4096), path);
  binary::Reader r(start, source);
  if (r.take(kMagic.size(), "magic") != kMagic)
    throw InputError(source, std::nullopt, "not an actseq shard (bad magic)");
  const std::uint32_t version = r.u32("format version");
  if (version != kShardFormatVersion)
    throw InputError(source, std::nullopt,
                     fmt::format("shard format version {}, expected {}", version, kShardFormatVersion));
  Header header;
  header.unit = r.u32("unit number");
  header.split = r.str("split");
  header.records_begin = r.position();
  return header;
}

std::uint64_t checksum_of_prefix(std::ifstream& in, std::uint64_t size) {
  Fnv1a64 hash;
  std::vector<char> buffer(kChunkBytes);
  in.clear();
  in.seekg(0);
  std::uint64_t left = size;
  while (left > 0 && in) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(left, buffer.size()));
    in.read(buffer.data(), static_cast<std::streamsize>(n));
    hash.update(std::string_view(buffer.data(), static_cast<std::size_t>(in.gcount())));
    left -= static_cast<std::uint64_t>(in.gcount());
  }
  return hash.value();
}

}  // namespace

void Fnv1a64::update(std::string_view bytes) {
  std::uint64_t h = state_;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  state_ = h;
}

std::uint64_t fnv1a64(std::string_view bytes) {
  Fnv1a64 hash;
  hash.update(bytes);
  return hash.value();
}

std::string to_hex(std::uint64_t value) { return fmt::format("{:016x}", value); }

ShardWriter::ShardWriter(std::filesystem::path path, std::uint32_t unit, std::string split)
    : path_(std::move(path)), file_(std::make_unique<AtomicFileWriter>(path_, true)) {
  info_.unit = unit;
  info_.split = std::move(split);
  std::string header;
  binary::Writer w(header);
  w.raw(kMagic);
  w.u32(kShardFormatVersion);
  w.u32(unit);
  w.str(info_.split);
  write(header);
}

ShardWriter::ShardWriter(ShardWriter&&) noexcept = default;
ShardWriter& ShardWriter::operator=(ShardWriter&&) noexcept = default;
ShardWriter::~ShardWriter() = default;

void ShardWriter::write(std::string_view bytes) {
  if (!file_) throw IoError("shard " + path_.string() + " already committed");
  file_->stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!file_->stream()) throw IoError("write failed for " + path_.string() + ": " + write_failure_reason(path_, errno));
  checksum_.update(bytes);
  offset_ += bytes.size();
}

void ShardWriter::add(const Sample& sample) {
  const std::string record = encode_sample(sample);
  if (record.size() > kMaxRecordBytes)
    throw InputError(fmt::format("sample {} encodes to {} bytes, over the {} byte limit", sample_id(sample),
                                 record.size(), kMaxRecordBytes));
  std::string prefix;
  binary::Writer(prefix).u32(static_cast<std::uint32_t>(record.size()));
  write(prefix);
  write(record);
  ++info_.sample_count;
}

void ShardWriter::add_excluded(const std::string& reason, std::uint64_t count) {
  if (reason.empty()) throw InputError("shard " + path_.string() + ": empty exclusion reason");
  info_.excluded[reason] += count;
}

ShardInfo ShardWriter::commit() {
  const std::uint64_t excluded_offset = offset_;
  std::string tail;
  binary::Writer w(tail);
  w.u32(static_cast<std::uint32_t>(info_.excluded.size()));
  for (const auto& [reason, count] : info_.excluded) {
    w.str(reason);
    w.u64(count);
  }
  w.u64(info_.sample_count);
  w.u64(excluded_offset);
  write(tail);
  info_.checksum = checksum_.value();
  std::string checksum;
  binary::Writer(checksum).u64(info_.checksum);
  file_->stream().write(checksum.data(), static_cast<std::streamsize>(checksum.size()));
  info_.size_bytes = offset_ + checksum.size();
  file_->commit();
  file_.reset();
  return info_;
}

ShardInfo verify_shard(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) throw IoError("cannot read shard " + source + ": " + ec.message());
  std::ifstream in = open_for_reading(path);
  const Header header = read_header(in, size, path);
  if (size < header.records_begin + 4 + kFooterBytes)
    throw InputError(source, std::nullopt, "bad checksum (file truncated or corrupted)");

  const std::string footer = read_exactly(in, size - kFooterBytes, kFooterBytes, path);
  binary::Reader f(footer, source);
  ShardInfo info;
  info.unit = header.unit;
  info.split = header.split;
  info.sample_count = f.u64("sample count");
  const std::uint64_t excluded_offset = f.u64("excluded offset");
  info.checksum = f.u64("checksum");
  info.size_bytes = size;
  if (checksum_of_prefix(in, size - 8) != info.checksum)
    throw InputError(source, std::nullopt, "bad checksum (file truncated or corrupted)");

  // The checksum holds, so what follows only fails for a file written by a broken writer.
  if (excluded_offset < header.records_begin || excluded_offset > size - kFooterBytes)
    throw InputError(source, std::nullopt, "bad layout: excluded-window block outside the file");
  const std::string excluded = read_exactly(in, excluded_offset, size - kFooterBytes - excluded_offset, path);
  binary::Reader e(excluded, source);
  const std::uint32_t reasons = e.u32("excluded count");
  for (std::uint32_t i = 0; i < reasons; ++i) {
    std::string reason = e.str("exclusion reason");
    info.excluded[std::move(reason)] = e.u64("exclusion count");
  }
  if (e.remaining() != 0) throw InputError(source, std::nullopt, "bad layout: bytes after the excluded-window block");
  return info;
}

ShardInfo read_shard(const std::filesystem::path& path,
                     const std::function<void(const RecordLocation&, std::string_view record)>& on_record) {
  ShardInfo info = verify_shard(path);
  const std::string source = path.string();
  std::ifstream in = open_for_reading(path);
  std::uint64_t offset = read_header(in, info.size_bytes, path).records_begin;
  in.clear();
  in.seekg(static_cast<std::streamoff>(offset));
  const std::uint64_t records_end = [&] {
    std::ifstream footer_in = open_for_reading(path);
    const std::string footer = read_exactly(footer_in, info.size_bytes - kFooterBytes, kFooterBytes, path);
    binary::Reader f(footer, source);
    f.u64("sample count");
    return f.u64("excluded offset");
  }();
  std::string record;
  for (std::uint64_t i = 0; i < info.sample_count; ++i) {
    std::array<char, 4> prefix{};
    in.read(prefix.data(), 4);
    if (in.gcount() != 4 || offset + 4 > records_end)
      throw InputError(source, std::nullopt, fmt::format("bad layout: record {} runs past the records", i));
    binary::Reader p(std::string_view(prefix.data(), 4), source);
    const std::uint32_t length = p.u32("record length");
    offset += 4;
    if (length > kMaxRecordBytes || offset + length > records_end)
      throw InputError(source, std::nullopt,
                       fmt::format("bad layout: record {} of {} bytes runs past the records", i, length));
    record.resize(length);
    in.read(record.data(), length);
    if (static_cast<std::uint32_t>(in.gcount()) != length)
      throw InputError(source, std::nullopt, fmt::format("truncated in record {}", i));
    on_record(RecordLocation{offset, length, fnv1a64(record)}, record);
    offset += length;
  }
  if (offset != records_end)
    throw InputError(source, std::nullopt,
                     fmt::format("bad layout: {} samples end at offset {}, the records at {}", info.sample_count,
                                 offset, records_end));
  return info;
}

std::string read_record(const std::filesystem::path& path, const RecordLocation& location) {
  std::ifstream in = open_for_reading(path);
  return read_record(in, path, location);
}

std::string read_record(std::ifstream& in, const std::filesystem::path& path, const RecordLocation& location) {
  in.clear();  // a stream reused after a failed read
  std::string record = read_exactly(in, location.offset, location.length, path);
  if (fnv1a64(record) != location.hash)
    throw InputError(
        path.string(), std::nullopt,
        fmt::format("bad checksum of the record at offset {} (file corrupted or index stale)", location.offset));
  return record;
}

}  // namespace actseq::data
