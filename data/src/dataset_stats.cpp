#include "actseq/data/dataset_stats.hpp"

#include <fmt/format.h>

#include <charconv>
#include <nlohmann/json.hpp>
#include <set>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"

namespace actseq::data {

using nlohmann::json;

namespace {

constexpr std::array<std::string_view, action_count> kActionTitles = {"Cruise", "Turn left", "Turn right",
                                                                      "Change left", "Change right"};

// 191841 -> "191,841"
std::string thousands(std::uint64_t n) {
  const std::string digits = std::to_string(n);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

double percent(std::uint64_t part, std::uint64_t whole) {
  return whole == 0 ? 0.0 : 100.0 * static_cast<double>(part) / static_cast<double>(whole);
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::string markdown_cell(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::uint64_t parse_hash(const json& j, const std::string& source) {
  const std::string text = j.get<std::string>();
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value, 16);
  if (text.size() != 16 || ec != std::errc() || end != text.data() + text.size())
    throw InputError(source, std::nullopt, "bad hash '" + text + "' (16 hex digits expected)");
  return value;
}

}  // namespace

std::uint64_t SplitStats::total_future_steps() const {
  std::uint64_t total = 0;
  for (std::uint64_t n : future_steps) total += n;
  return total;
}

std::uint64_t SplitStats::excluded_windows() const {
  std::uint64_t total = 0;
  for (const auto& [reason, count] : excluded) total += count;
  return total;
}

double SplitStats::labelable_fraction() const {
  return windows() == 0 ? 0.0 : static_cast<double>(samples) / static_cast<double>(windows());
}

double SplitStats::share(Action action) const {
  const std::uint64_t total = total_future_steps();
  return total == 0 ? 0.0
                    : static_cast<double>(future_steps[static_cast<std::size_t>(action)]) / static_cast<double>(total);
}

const SplitStats* DatasetStats::find(std::string_view split) const {
  for (const SplitStats& s : splits)
    if (s.split == split) return &s;
  return nullptr;
}

DatasetStats compute_stats(const DatasetReader& dataset) {
  DatasetStats stats;
  ContentHasher content;
  for (const SplitEntry& entry : dataset.manifest().splits) {
    SplitStats split;
    split.split = entry.name;
    split.excluded = entry.excluded;
    Fnv1a64 hash;
    dataset.for_each_record(entry.name, [&](std::string_view record) {
      const Sample sample = decode_sample(record, fmt::format("{} sample {}", entry.name, split.samples));
      for (Action a : sample.future_labels) ++split.future_steps[static_cast<std::size_t>(a)];
      ++split.samples;
      hash_record(hash, record);
    });
    split.hash = hash.value();
    content.add_split(split.split, split.samples, split.hash);
    stats.splits.push_back(std::move(split));
  }
  stats.content_hash = content.value();
  return stats;
}

std::string format_stats_markdown(const DatasetStats& stats) {
  std::string out = "## Label distribution (Table I)\n\n";
  out += "| Split | Total |";
  for (std::string_view title : kActionTitles) out += fmt::format(" {} |", title);
  out += "\n|:------|------:|";
  for (std::size_t a = 0; a < action_count; ++a) out += "------:|";
  out += "\n";
  for (const SplitStats& s : stats.splits) {
    out += fmt::format("| {} | {} |", markdown_cell(s.split), thousands(s.samples));
    for (Action a : all_actions) out += fmt::format(" {:.1f}% |", 100.0 * s.share(a));
    out += "\n";
  }
  out +=
      "\nShares are of all future steps (the labels of the 3 s horizon). Windows that are not labelable are not "
      "in this table.\n\n## Candidate windows\n\n";
  out += "| Split | Windows | Labelable | Labelable share |\n|:------|--------:|----------:|----------------:|\n";
  for (const SplitStats& s : stats.splits)
    out += fmt::format("| {} | {} | {} | {:.1f}% |\n", markdown_cell(s.split), thousands(s.windows()),
                       thousands(s.samples), 100.0 * s.labelable_fraction());
  bool any_excluded = false;
  for (const SplitStats& s : stats.splits) any_excluded = any_excluded || !s.excluded.empty();
  if (any_excluded) {
    out +=
        "\n| Split | Excluded because | Windows | Share of windows "
        "|\n|:------|:-----------------|--------:|--------:|\n";
    for (const SplitStats& s : stats.splits)
      for (const auto& [reason, count] : s.excluded)
        out += fmt::format("| {} | {} | {} | {:.1f}% |\n", markdown_cell(s.split), markdown_cell(reason),
                           thousands(count), percent(count, s.windows()));
  }
  out += fmt::format("\nContent hash: `{}`\n", to_hex(stats.content_hash));
  return out;
}

std::string format_label_csv(const DatasetStats& stats) {
  std::string out = "split,samples,future_steps";
  for (Action a : all_actions) out += fmt::format(",{}_percent", to_code(a));
  out += "\n";
  for (const SplitStats& s : stats.splits) {
    out += fmt::format("{},{},{}", csv_field(s.split), s.samples, s.total_future_steps());
    for (Action a : all_actions) out += fmt::format(",{:.3f}", 100.0 * s.share(a));
    out += "\n";
  }
  return out;
}

std::string format_windows_csv(const DatasetStats& stats) {
  std::string out = "split,outcome,windows,percent_of_windows\n";
  for (const SplitStats& s : stats.splits) {
    out += fmt::format("{},labelable,{},{:.3f}\n", csv_field(s.split), s.samples, percent(s.samples, s.windows()));
    for (const auto& [reason, count] : s.excluded)
      out +=
          fmt::format("{},{},{},{:.3f}\n", csv_field(s.split), csv_field(reason), count, percent(count, s.windows()));
  }
  return out;
}

void write_stats(const DatasetStats& stats, const std::filesystem::path& dir) {
  write_file_atomically(dir / "label_distribution.md", format_stats_markdown(stats));
  write_file_atomically(dir / "label_distribution.csv", format_label_csv(stats));
  write_file_atomically(dir / "windows.csv", format_windows_csv(stats));
}

std::string format_golden(const DatasetStats& stats) {
  json splits = json::array();
  for (const SplitStats& s : stats.splits) {
    json steps = json::object();
    for (Action a : all_actions) steps[std::string(to_code(a))] = s.future_steps[static_cast<std::size_t>(a)];
    splits.push_back({{"name", s.split},
                      {"samples", s.samples},
                      {"future_steps", steps},
                      {"excluded", s.excluded},
                      {"hash", to_hex(s.hash)}});
  }
  const json golden = {{"format", "actseq-dataset-golden"},
                       {"version", 1},
                       {"splits", splits},
                       {"content_hash", to_hex(stats.content_hash)}};
  return golden.dump(2) + "\n";
}

DatasetStats parse_golden(std::string_view text, const std::string& source) {
  try {
    const json j = json::parse(text);
    if (j.value("format", "") != "actseq-dataset-golden")
      throw InputError(source, std::nullopt, "not an actseq dataset golden file");
    if (j.at("version").get<int>() != 1)
      throw InputError(source, std::nullopt, fmt::format("golden version {}, expected 1", j.at("version").get<int>()));
    DatasetStats stats;
    for (const json& s : j.at("splits")) {
      SplitStats split;
      split.split = s.at("name").get<std::string>();
      split.samples = s.at("samples").get<std::uint64_t>();
      for (Action a : all_actions)
        split.future_steps[static_cast<std::size_t>(a)] =
            s.at("future_steps").at(std::string(to_code(a))).get<std::uint64_t>();
      split.excluded = s.at("excluded").get<WindowCounts>();
      split.hash = parse_hash(s.at("hash"), source);
      stats.splits.push_back(std::move(split));
    }
    stats.content_hash = parse_hash(j.at("content_hash"), source);
    return stats;
  } catch (const json::exception& e) {
    throw InputError(source, std::nullopt, e.what());
  }
}

DatasetStats read_golden(const std::filesystem::path& path) { return parse_golden(read_file(path), path.string()); }

std::vector<std::string> golden_differences(const DatasetStats& expected, const DatasetStats& actual) {
  std::vector<std::string> out;
  for (const SplitStats& e : expected.splits)
    if (!actual.find(e.split))
      out.push_back(fmt::format("split '{}': in the golden file, not in the dataset", e.split));
  for (const SplitStats& a : actual.splits) {
    const SplitStats* e = expected.find(a.split);
    if (!e) {
      out.push_back(fmt::format("split '{}': in the dataset, not in the golden file", a.split));
      continue;
    }
    const std::string& name = a.split;
    if (e->samples != a.samples)
      out.push_back(fmt::format("{}: {} samples expected, {} actual", name, e->samples, a.samples));
    for (Action action : all_actions) {
      const std::size_t i = static_cast<std::size_t>(action);
      if (e->future_steps[i] == a.future_steps[i] && e->total_future_steps() == a.total_future_steps()) continue;
      out.push_back(
          fmt::format("{}: share of {} {:.2f}% expected, {:.2f}% actual ({} of {} future steps expected, "
                      "{} of {} actual)",
                      name, to_code(action), 100.0 * e->share(action), 100.0 * a.share(action), e->future_steps[i],
                      e->total_future_steps(), a.future_steps[i], a.total_future_steps()));
    }
    std::set<std::string> reasons;
    for (const auto& [reason, count] : e->excluded) reasons.insert(reason);
    for (const auto& [reason, count] : a.excluded) reasons.insert(reason);
    for (const std::string& reason : reasons) {
      const auto ei = e->excluded.find(reason);
      const auto ai = a.excluded.find(reason);
      const std::uint64_t expected_count = ei == e->excluded.end() ? 0 : ei->second;
      const std::uint64_t actual_count = ai == a.excluded.end() ? 0 : ai->second;
      if (expected_count != actual_count)
        out.push_back(fmt::format("{}: windows excluded for '{}': {} expected, {} actual", name, reason, expected_count,
                                  actual_count));
    }
    if (e->hash != a.hash)
      out.push_back(fmt::format("{}: hash of the samples {} expected, {} actual (sample contents differ)", name,
                                to_hex(e->hash), to_hex(a.hash)));
  }
  if (expected.content_hash != actual.content_hash)
    out.push_back(
        fmt::format("content hash {} expected, {} actual", to_hex(expected.content_hash), to_hex(actual.content_hash)));
  return out;
}

DatasetStats write_verified_stats(const std::filesystem::path& dataset, const std::filesystem::path& dir) {
  const DatasetReader reader(dataset);
  reader.verify();  // as dataset check: a shard with a damaged header or checksum is refused, not counted
  DatasetStats stats = compute_stats(reader);
  write_stats(stats, dir);
  return stats;
}

GoldenCheck check_golden(const std::filesystem::path& dataset, const std::filesystem::path& golden, bool write) {
  // --write must not replace a file of the dataset it describes (--golden DS/manifest.json).
  if (write) IoPaths().input_folder("the dataset", dataset).output_file("--golden", golden).check();
  const DatasetReader reader(dataset);
  reader.verify();  // every shard and map against its checksum, before counting anything
  const DatasetStats actual = compute_stats(reader);
  if (write) {
    write_file_atomically(golden, format_golden(actual));
    return {actual.content_hash, {}};
  }
  return {actual.content_hash, golden_differences(read_golden(golden), actual)};
}

}  // namespace actseq::data
