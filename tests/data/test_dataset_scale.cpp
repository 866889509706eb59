// Streaming: building and reading a dataset keeps memory bounded by the index, not by the samples.
//
// Default size is small enough for the unit suite; the target (peak RSS <= 2 GB for 200,000 samples) is
// measured with:  ACTSEQ_DATASET_SCALE_SAMPLES=200000 test_data_dataset --gtest_filter='DatasetScale.*'
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "actseq/data/dataset_stats.hpp"
#include "test_dataset_samples.hpp"

namespace actseq::data {
namespace {

std::size_t samples_to_build() {
  const char* text = std::getenv("ACTSEQ_DATASET_SCALE_SAMPLES");
  return text ? static_cast<std::size_t>(std::strtoull(text, nullptr, 10)) : 5000;
}

double resident_mb() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double peak_resident_mb() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

// Argoverse-like track id: "00000000-0000-0000-0000-000000012345".
std::string uuid_like(std::size_t n) {
  char id[48];
  std::snprintf(id, sizeof id, "00000000-0000-0000-0000-%012zu", n);
  return id;
}

// An Argoverse-like window: the target and 29 others with UUID-long ids, most present at every step.
Sample busy_sample(std::size_t n) {
  Sample s = test::synthetic_sample("scene-" + std::to_string(n / 4), static_cast<int>(n % 1000),
                                    test::labels_with(n % 7 == 0 ? Action::change_left : Action::cruise, 10, 10));
  s.target_id = s.agents[1].id = uuid_like(n);
  for (int a = 0; a < 27; ++a) {
    AgentHistory other{uuid_like(n * 100 + static_cast<std::size_t>(a) + 1'000'000'000), ObjectType::others, {}};
    for (int k = 0; k < 20; ++k)
      other.observed.push_back(k >= a % 5 ? std::optional(AgentState{float(a), float(k), 1.0f, 0.5f}) : std::nullopt);
    s.agents.push_back(std::move(other));
  }
  return s;
}

TEST(DatasetScale, BuildAndStatsStayWithinMemoryBoundedByTheIndex) {
  const std::size_t total = samples_to_build();
  const std::size_t per_unit = 1000;
  const std::uint32_t units = static_cast<std::uint32_t>((total + per_unit - 1) / per_unit);
  test::TempDir dir{"dataset_scale"};
  const double rss_before = resident_mb();
  const auto start = std::chrono::steady_clock::now();

  DatasetBuildOptions options;
  options.unit_count = units;
  DatasetWriter writer(dir.path(), options);
  writer.add_map("TEST.xml", test::kSmallMap);
  std::size_t n = 0;
  for (std::uint32_t u = 0; u < units; ++u) {
    UnitWriter unit = writer.begin_unit(BuildUnit{u}, u % 5 == 4 ? "val" : "train");
    for (std::size_t i = 0; i < per_unit && n < total; ++i) unit.add(busy_sample(n++));
    unit.add_excluded("gap over 0.3 s in the target track", 3);
    unit.commit();
  }
  const Manifest manifest = writer.finalize();
  const auto built = std::chrono::steady_clock::now();
  const DatasetStats stats = compute_stats(DatasetReader(dir.path()));
  const auto counted = std::chrono::steady_clock::now();

  std::uint64_t bytes = 0;
  for (const ShardEntry& s : manifest.shards) bytes += s.bytes;
  const double growth_mb = peak_resident_mb() - rss_before;
  std::printf("%zu samples, %.1f MB of shards: build+finalize %.1f s, stats %.1f s, peak RSS growth %.1f MB\n", total,
              static_cast<double>(bytes) / 1e6, std::chrono::duration<double>(built - start).count(),
              std::chrono::duration<double>(counted - built).count(), growth_mb);
  EXPECT_EQ(stats.splits[0].samples + stats.splits[1].samples, total);
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer quarantines freed memory: RSS says nothing about the code here";
#endif
  // Index entries, sample ids and scene names: well under 1 KB a sample, plus buffers. Holding the samples
  // themselves (~10 KB each in memory) would break this.
  EXPECT_LT(growth_mb, 64.0 + 1.5e-3 * static_cast<double>(total));
}

}  // namespace
}  // namespace actseq::data
