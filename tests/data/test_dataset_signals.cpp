// Traffic-light state records: their text format, the per-lane lookup, and their place in a dataset folder (stored
// beside the maps, covered by the manifest's checksums; a dataset without them reads as "no signal states").
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/data/signals.hpp"
#include "test_dataset_samples.hpp"

namespace actseq::data {
namespace {

using test::error_of;
using test::TempDir;

// The junction lane :C_0_0 turns green at step 1, amber at 301, red at 331; :C_1_0 the other way round.
constexpr std::string_view kTwoLanes =
    "# actseq-signals 1 step_length_s=0.1\n"
    "STEP,LANE_ID,STATE\n"
    "1,:C_0_0,G\n"
    "1,:C_1_0,r\n"
    "301,:C_0_0,y\n"
    "331,:C_0_0,r\n"
    "331,:C_1_0,G\n";

TEST(SignalRecord, TextRoundTripsAndKeepsChangesOnly) {
  const SignalRecord record = parse_signal_record(kTwoLanes, "signals.csv");
  EXPECT_DOUBLE_EQ(record.step_length_s, 0.1);
  ASSERT_EQ(record.changes.size(), 5u);
  EXPECT_EQ(record.changes[2], (SignalChange{301, ":C_0_0", 'y'}));
  EXPECT_EQ(format_signal_record(record), kTwoLanes);
  // A network without traffic lights: the header alone, which is "known: none".
  const SignalRecord none = parse_signal_record("# actseq-signals 1 step_length_s=0.1\nSTEP,LANE_ID,STATE\n", "x");
  EXPECT_TRUE(none.changes.empty());
}

TEST(SignalRecord, MalformedRowsAreRefusedOnTheirLine) {
  const std::string header = "# actseq-signals 1 step_length_s=0.1\nSTEP,LANE_ID,STATE\n";
  EXPECT_EQ(error_of([&] { parse_signal_record(header + "5,:C_0_0,G\n2,:C_1_0,r\n", "s.csv"); }),
            "s.csv:4: row out of order (step 2, lane :C_1_0): rows go by step, then lane id");
  EXPECT_EQ(error_of([&] { parse_signal_record(header + "5,:C_0_0,G\n9,:C_0_0,G\n", "s.csv"); }),
            "s.csv:4: lane :C_0_0 repeats state 'G': only changes are stored");
  EXPECT_EQ(error_of([&] { parse_signal_record(header + "5,:C_0_0,x\n", "s.csv"); }),
            "s.csv:3: bad signal state 'x' (one of r y u s g G o O)");
  EXPECT_EQ(error_of([&] { parse_signal_record("STEP,LANE_ID,STATE\n", "s.csv"); }),
            "s.csv:1: not an actseq signal record (no '# actseq-signals' header)");
  EXPECT_EQ(error_of([&] { parse_signal_record("# actseq-signals 2 step_length_s=0.1\n", "s.csv"); }),
            "s.csv:1: signal record format '2', expected 1");
}

TEST(SignalTimeline, ALanesLetterHoldsFromItsRowToTheNextAndIsUnknownBefore) {
  const SignalTimeline timeline(parse_signal_record(kTwoLanes, "signals.csv"));
  ASSERT_EQ(timeline.lane_ids(), (std::vector<std::string>{":C_0_0", ":C_1_0"}));
  EXPECT_EQ(timeline.letter_at(0, 0), std::nullopt);
  EXPECT_EQ(timeline.letter_at(0, 1), 'G');
  EXPECT_EQ(timeline.letter_at(0, 300), 'G');
  EXPECT_EQ(timeline.letter_at(0, 301), 'y');
  EXPECT_EQ(timeline.letter_at(0, 5000), 'r');
  EXPECT_EQ(timeline.letter_at(1, 330), 'r');
  EXPECT_EQ(timeline.letter_at(1, 331), 'G');
  EXPECT_EQ(timeline.step_at(30.1), 301u);  // sample times are sums of 0.1 s steps: rounded, not truncated
  EXPECT_EQ(signal_state_of('y'), SignalState::stop);
  EXPECT_EQ(signal_state_of('s'), SignalState::stop);
  EXPECT_EQ(signal_state_of('g'), SignalState::go);
  EXPECT_EQ(signal_state_of('O'), std::nullopt);
}

TEST(DatasetSignals, StoredBesideTheMapAndCoveredByTheManifestChecksums) {
  TempDir dir{"dataset_signals"};
  {
    DatasetWriter writer(dir.path(), test::small_build_options());
    writer.add_map("TEST.xml", test::kSmallMap);
    writer.add_signals("TEST.xml", kTwoLanes);
    writer.add_signals("TEST.xml", kTwoLanes);  // the same bytes again: a no-op (a resumed build)
    for (std::size_t u = 0; u < 4; ++u) test::write_small_unit(writer, u, test::small_units());
    writer.finalize();
  }
  const DatasetReader reader(dir.path());
  EXPECT_TRUE(reader.has_signals());
  ASSERT_EQ(reader.manifest().signals.size(), 1u);
  EXPECT_EQ(reader.manifest().signals[0].map_key, "TEST.xml");
  EXPECT_EQ(read_file(dir / "signals/TEST.xml.csv"), kTwoLanes);
  EXPECT_EQ(reader.signals("TEST.xml"), parse_signal_record(kTwoLanes, "x"));
  EXPECT_EQ(reader.signals("OTHER.xml"), std::nullopt);
  EXPECT_NO_THROW(reader.verify());

  // The samples, index and content hash do not depend on the signals: the same as the plain small dataset.
  TempDir plain{"dataset_signals_plain"};
  const Manifest without = test::build_small_dataset(plain.path());
  EXPECT_EQ(reader.manifest().content_hash, without.content_hash);
  EXPECT_EQ(read_file(dir / "index.bin"), read_file(plain / "index.bin"));

  // An edited record (same size) is found by its checksum.
  std::string edited(kTwoLanes);
  edited[edited.size() - 2] = 'g';
  write_file_atomically(dir / "signals/TEST.xml.csv", edited);
  EXPECT_NE(error_of([&] { reader.verify(); }).find("signals TEST.xml.csv: bad checksum"), std::string::npos)
      << error_of([&] { reader.verify(); });
  EXPECT_NE(error_of([&] { (void)reader.signals("TEST.xml"); }).find("bad checksum"), std::string::npos);
}

TEST(DatasetSignals, ADatasetWithoutSignalRecordsReadsAsAbsentAndItsManifestIsUnchanged) {
  TempDir dir{"dataset_no_signals"};
  test::build_small_dataset(dir.path());
  const DatasetReader reader(dir.path());
  EXPECT_FALSE(reader.has_signals());
  EXPECT_EQ(reader.signals("TEST.xml"), std::nullopt);
  // The manifest of a dataset without signals has no "signals" key: byte-identical to the format before them.
  EXPECT_FALSE(nlohmann::json::parse(read_file(dir / "manifest.json")).contains("signals"));
}

TEST(DatasetSignals, BadRecordsAndRecordsOfUnknownMapsAreRefused) {
  TempDir dir{"dataset_signals_bad"};
  DatasetWriter writer(dir.path(), test::small_build_options());
  writer.add_map("TEST.xml", test::kSmallMap);
  EXPECT_EQ(error_of([&] { writer.add_signals("TEST.xml", "1,:C_0_0,G\n"); }),
            "signals for map 'TEST.xml':1: not an actseq signal record (no '# actseq-signals' header)");
  writer.add_signals("GONE.xml", kTwoLanes);
  for (std::size_t u = 0; u < 4; ++u) test::write_small_unit(writer, u, test::small_units());
  EXPECT_NE(error_of([&] { writer.finalize(); }).find("signals for map 'GONE.xml', which is not stored"),
            std::string::npos)
      << error_of([&] { writer.finalize(); });
  EXPECT_FALSE(valid_split_name("signals"));  // the folder of the records is not a split
}

}  // namespace
}  // namespace actseq::data
