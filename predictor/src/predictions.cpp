#include "actseq/predictor/predictions.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <fstream>
#include <string_view>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/data/dataset.hpp"

namespace actseq::predictor {

namespace {

constexpr std::string_view kMagic = "ACTPRED";
constexpr std::size_t kMaxSteps = 10'000;  // a header claiming more is damaged, not a long horizon

void put_le(std::string& out, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xffu));
}
void put_string(std::string& out, std::string_view s) {
  put_le(out, s.size(), 4);
  out.append(s);
}

std::uint64_t get_le(std::string_view bytes) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  return v;
}

std::string encode_header(const PredictionsHeader& header, std::uint64_t count) {
  std::string out(kMagic);
  put_le(out, kPredictionsFormatVersion, 4);
  put_le(out, header.steps, 4);
  put_le(out, data::action_count, 4);
  put_le(out, header.dataset_content_hash, 8);
  put_string(out, header.split);
  put_string(out, header.source);
  put_le(out, count, 8);
  return out;
}

std::optional<std::string> header_problem(const PredictionsHeader& header) {
  if (header.steps == 0 || header.steps > kMaxSteps) return fmt::format("{} steps (1 to {})", header.steps, kMaxSteps);
  if (!data::valid_split_name(header.split)) return fmt::format("split name '{}' is not a valid one", header.split);
  if (header.source.empty() || header.source.size() > kMaxSourceNameBytes)
    return fmt::format("source name of {} bytes (1 to {})", header.source.size(), kMaxSourceNameBytes);
  for (const char c : header.source)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return "source name has control characters";
  return std::nullopt;
}

// Reads a file in order, keeping the FNV-1a 64 of every byte read; truncation is an InputError naming the field.
class HashingReader {
 public:
  explicit HashingReader(const std::filesystem::path& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw IoError("cannot open " + path.string());
  }
  std::string take(std::size_t size, const char* field) {
    std::string bytes(size, '\0');
    in_.read(bytes.data(), static_cast<std::streamsize>(size));
    if (static_cast<std::size_t>(in_.gcount()) != size)
      throw InputError(path_.string(), std::nullopt, fmt::format("truncated at {} (offset {})", field, offset_));
    offset_ += size;
    hash_.update(bytes);
    return bytes;
  }
  std::uint64_t u32(const char* field) { return get_le(take(4, field)); }
  std::uint64_t u64(const char* field) { return get_le(take(8, field)); }
  std::string str(const char* field, std::size_t max_bytes) {
    const std::uint64_t size = u32(field);
    if (size > max_bytes)
      throw InputError(path_.string(), std::nullopt,
                       fmt::format("{} of {} bytes (at most {})", field, size, max_bytes));
    return take(size, field);
  }
  std::uint64_t hash() const { return hash_.value(); }
  std::uint64_t offset() const { return offset_; }

 private:
  std::filesystem::path path_;
  std::ifstream in_;
  data::Fnv1a64 hash_;
  std::uint64_t offset_ = 0;
};

}  // namespace

std::optional<std::string> probability_problem(std::span<const float> row, std::size_t steps) {
  if (row.size() != steps * data::action_count)
    return fmt::format("{} values, not {} steps x {} classes", row.size(), steps, data::action_count);
  for (std::size_t t = 0; t < steps; ++t) {
    double sum = 0;
    for (std::size_t c = 0; c < data::action_count; ++c) {
      const float p = row[t * data::action_count + c];
      const auto code = data::to_code(data::all_actions[c]);
      if (!std::isfinite(p)) return fmt::format("step {}: class {} is not finite", t, code);
      if (p < 0.0f || p > 1.0f) return fmt::format("step {}: class {} is {}, outside [0, 1]", t, code, p);
      sum += p;
    }
    if (std::abs(sum - 1.0) > kProbabilitySumTolerance)
      return fmt::format("step {}: classes sum to {:.6f}, not 1", t, sum);
  }
  return std::nullopt;
}

PredictionsWriter::PredictionsWriter(std::filesystem::path path, PredictionsHeader header, std::uint64_t count)
    : path_(std::move(path)), header_(std::move(header)), count_(count) {
  if (const auto problem = header_problem(header_))
    throw ConfigError(fmt::format("predictions {}: {}", path_.string(), *problem));
  file_ = std::make_unique<AtomicFileWriter>(path_, /*binary=*/true);
  put(encode_header(header_, count_));
}

PredictionsWriter::~PredictionsWriter() = default;

void PredictionsWriter::put(const std::string& bytes) {
  hash_.update(bytes);
  file_->stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void PredictionsWriter::add(std::uint64_t position, std::span<const float> probabilities) {
  if (added_ == count_)
    throw ConfigError(fmt::format("predictions {}: more than the {} rows announced", path_.string(), count_));
  if (last_position_ && position <= *last_position_)
    throw ConfigError(fmt::format("predictions {}: position {} after {} (positions must increase)", path_.string(),
                                  position, *last_position_));
  if (const auto problem = probability_problem(probabilities, header_.steps))
    throw ConfigError(fmt::format("predictions {}: sample at position {}: {}", path_.string(), position, *problem));
  std::string bytes;
  bytes.reserve(8 + 4 * probabilities.size());
  put_le(bytes, position, 8);
  for (const float p : probabilities) put_le(bytes, std::bit_cast<std::uint32_t>(p), 4);
  put(bytes);
  last_position_ = position;
  ++added_;
}

void PredictionsWriter::commit() {
  if (added_ != count_)
    throw ConfigError(fmt::format("predictions {}: {} rows written, {} announced", path_.string(), added_, count_));
  std::string trailer;
  put_le(trailer, hash_.value(), 8);
  file_->stream().write(trailer.data(), static_cast<std::streamsize>(trailer.size()));
  file_->commit();
}

void write_predictions(const Predictions& predictions, const std::filesystem::path& path) {
  if (predictions.probabilities.size() != predictions.size() * predictions.row_values())
    throw ConfigError(fmt::format("predictions {}: {} values for {} rows of {}", path.string(),
                                  predictions.probabilities.size(), predictions.size(), predictions.row_values()));
  PredictionsWriter writer(path, predictions.header, predictions.size());
  for (std::size_t i = 0; i < predictions.size(); ++i) writer.add(predictions.positions[i], predictions.row(i));
  writer.commit();
}

Predictions read_predictions(const std::filesystem::path& path) {
  const std::string name = path.string();
  const auto fail = [&](const std::string& what) { return InputError(name, std::nullopt, what); };
  std::error_code ec;
  const std::uintmax_t file_bytes = std::filesystem::file_size(path, ec);
  if (ec) throw IoError(fmt::format("cannot read {}: {}", name, ec.message()));

  HashingReader in(path);
  if (in.take(kMagic.size(), "magic") != kMagic) throw fail("not a predictions file (no ACTPRED magic)");
  const std::uint64_t version = in.u32("version");
  if (version != kPredictionsFormatVersion)
    throw fail(fmt::format("format version {} (this build reads {})", version, kPredictionsFormatVersion));
  Predictions out;
  out.header.steps = in.u32("steps");
  const std::uint64_t classes = in.u32("classes");
  if (classes != data::action_count) throw fail(fmt::format("{} classes, not {}", classes, data::action_count));
  out.header.dataset_content_hash = in.u64("dataset content hash");
  out.header.split = in.str("split", 64);
  out.header.source = in.str("source", kMaxSourceNameBytes);
  if (const auto problem = header_problem(out.header)) throw fail(*problem);
  const std::uint64_t count = in.u64("count");
  // The size is known from the header: check it before allocating, so a damaged count cannot exhaust memory.
  const std::uint64_t row_bytes = 8 + 4 * out.row_values();
  const std::uint64_t expected = in.offset() + count * row_bytes + 8;
  if (count > file_bytes / row_bytes || expected != file_bytes)
    throw fail(fmt::format("{} bytes, but the header's {} rows need {}{}", file_bytes, count,
                           count > file_bytes / row_bytes ? "more" : std::to_string(expected),
                           expected > file_bytes ? " (truncated?)" : ""));
  out.positions.reserve(count);
  out.probabilities.resize(count * out.row_values());
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::uint64_t position = in.u64("position");
    if (!out.positions.empty() && position <= out.positions.back())
      throw fail(
          fmt::format("row {}: position {} after {} (positions must increase)", i, position, out.positions.back()));
    out.positions.push_back(position);
    const std::string values = in.take(4 * out.row_values(), "probabilities");
    float* row = out.probabilities.data() + i * out.row_values();
    for (std::size_t k = 0; k < out.row_values(); ++k)
      row[k] = std::bit_cast<float>(static_cast<std::uint32_t>(get_le(std::string_view(values).substr(4 * k, 4))));
    if (const auto problem = probability_problem(out.row(i), out.header.steps))
      throw fail(fmt::format("sample at position {}: {}", position, *problem));
  }
  const std::uint64_t computed = in.hash();
  const std::uint64_t stored = in.u64("trailer");
  if (stored != computed)
    throw fail(fmt::format("checksum mismatch (trailer {}, contents {}): the file is damaged", data::to_hex(stored),
                           data::to_hex(computed)));
  return out;
}

}  // namespace actseq::predictor
