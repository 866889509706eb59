// label_recording (the `actseq label` pipeline): the streamed outputs are the in-memory labeler's, for any thread
// count, and a failure leaves no output.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/labeler/label_io.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/pipeline/label_recording.hpp"
#include "actseq/test/map_builders.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "labeler_fixtures.hpp"

namespace actseq::pipeline {
namespace {

namespace fs = std::filesystem;

// The 3-lane corridor of test::three_lane_corridor (rotated 0.4 rad) as Argoverse 1 XML, and six tracks on it:
// four cruising or changing lanes (a0 -> a1 and back), a 0.5 s blip (not selected by --agents all) and one
// 40 m beside the road (not labelable: off the map).
class LabelRecording : public ::testing::Test {
 protected:
  void SetUp() override {
    map::write_argoverse1_xml(graph, map_path);
    data::Scene scene;
    scene.city = "PIT";
    for (int i = 0; i < 4; ++i) {
      test::DriveSpec spec{{i % 2 ? "a1" : "a0", i % 2 ? "b1" : "b0"}, 10.0 + 5 * i, 10, 8, 10, 315969629.0};
      if (i % 2 == 0) spec.lateral = test::ramp_lane_change(2.0 + i * 0.5, 3.0, 3.5);
      data::Track track = test::with_noise(test::drive(graph, spec), 0.3, 40 + i);
      track.id = "car" + std::to_string(i);
      track.type = i == 0 ? data::ObjectType::agent : data::ObjectType::others;
      scene.tracks.push_back(track);
    }
    data::Track blip = test::drive(graph, {{"a2"}, 30, 11, 0.5, 10, 315969629.0});
    blip.id = "blip";
    blip.type = data::ObjectType::others;
    test::DriveSpec beside{{"a2"}, 30, 8, 5, 10, 315969629.0};
    beside.lateral = test::fixed_offset(40.0);
    data::Track away = test::drive(graph, beside);
    away.id = "away";
    away.type = data::ObjectType::others;
    scene.tracks.push_back(blip);
    scene.tracks.push_back(away);
    data::write_argoverse_csv(scene, tracks_path);
  }

  LabelRecordingOptions options(unsigned threads) const {
    LabelRecordingOptions o;
    o.map_path = map_path;
    o.tracks_path = tracks_path;
    o.labels_path = dir / "labels.csv";
    o.summary_path = dir / "summary.jsonl";
    o.agents = labeler::AgentSelection::all;
    o.threads = threads;
    return o;
  }

  map::LaneGraph graph = test::three_lane_corridor(0.4);
  test::ScratchDir dir{"label_recording"};
  fs::path map_path = dir / "pruned_argoverse_PIT_1_vector_map.xml";
  fs::path tracks_path = dir / "scene.csv";
};

TEST_F(LabelRecording, WritesWhatTheInMemoryLabelerWritesForAnyThreadCount) {
  // The reference: the whole scene labelled at once and formatted at once.
  const map::LoadedMap loaded = map::read_map(map_path);
  const auto labels = labeler::label_scene(loaded.graph, data::read_argoverse_csv(tracks_path),
                                           labeler::LabelerParams{}, labeler::AgentSelection::all, 1);
  const std::string expected_labels = labeler::format_labels_csv(loaded.graph, labels);
  const std::string expected_summary = labeler::format_summary_jsonl(labels);
  ASSERT_EQ(labels.size(), 5u);

  for (unsigned threads : {1u, 2u, 3u}) {
    const LabelRecordingReport report = label_recording(options(threads));
    EXPECT_EQ(read_file(dir / "labels.csv"), expected_labels) << threads << " threads";
    EXPECT_EQ(read_file(dir / "summary.jsonl"), expected_summary) << threads << " threads";
    EXPECT_EQ(report.tracks, 5u);
    EXPECT_EQ(report.labelable, 4u);
    EXPECT_EQ(report.steps, 4u * 81 + 51);
    ASSERT_EQ(report.not_labelable.size(), 1u);
    EXPECT_EQ(report.not_labelable[0].track_id, "away");
    EXPECT_NE(report.not_labelable[0].reason.find("off the map"), std::string::npos);
  }
}

TEST_F(LabelRecording, PlotsEveryLabelledTrackUnderItsIndex) {
  LabelRecordingOptions o = options(2);
  o.plot_dir = dir / "plots";
  o.plot_track = [](const map::LaneGraph&, const data::Track& raw, const labeler::TrackLabels& labels,
                    const fs::path& png) {
    EXPECT_EQ(raw.id, labels.track_id);
    write_file_atomically(png, labels.track_id);
  };
  const LabelRecordingReport report = label_recording(o);
  EXPECT_EQ(report.plots, 5u);
  EXPECT_EQ(read_file(dir / "plots" / "0000_car0.png"), "car0");
  EXPECT_EQ(read_file(dir / "plots" / "0004_away.png"), "away");
  EXPECT_EQ(plot_file_name(12, "a/b c"), "0012_a_b_c.png");
}

TEST_F(LabelRecording, AFailureLeavesNoOutputAndIsTheFirstInFileOrder) {
  LabelRecordingOptions o = options(2);
  o.plot_dir = dir / "plots";
  std::atomic<int> calls{0};
  o.plot_track = [&](const map::LaneGraph&, const data::Track& raw, const labeler::TrackLabels&, const fs::path&) {
    ++calls;
    if (raw.id != "car0") throw IoError("cannot draw " + raw.id);
  };
  try {
    label_recording(o);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_STREQ(e.what(), "cannot draw car1");  // car2.. may fail first on another thread: file order decides
  }
  EXPECT_GE(calls.load(), 2);
  EXPECT_FALSE(fs::exists(dir / "labels.csv"));
  EXPECT_FALSE(fs::exists(dir / "summary.jsonl"));
  EXPECT_FALSE(fs::exists(dir / "plots"));
}

TEST_F(LabelRecording, FocalNeedsAnAgentAndInputErrorsNameTheFile) {
  LabelRecordingOptions o = options(1);
  o.agents = labeler::AgentSelection::focal;
  const LabelRecordingReport report = label_recording(o);
  EXPECT_EQ(report.tracks, 1u);  // car0 only
  fs::remove(dir / "labels.csv");
  fs::remove(dir / "summary.jsonl");

  write_file_atomically(dir / "no_agent.csv", "TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\n1,a,AV,0,0,PIT\n");
  o.tracks_path = dir / "no_agent.csv";
  EXPECT_THROW(label_recording(o), InputError);
  o.tracks_path = dir / "missing.csv";
  EXPECT_THROW(label_recording(o), IoError);
  EXPECT_FALSE(fs::exists(dir / "labels.csv"));
  EXPECT_FALSE(fs::exists(dir / "summary.jsonl"));

  o.tracks_path = tracks_path;
  o.labels_path.clear();
  EXPECT_THROW(label_recording(o), ConfigError);
  o.labels_path = dir / "labels.csv";
  o.threads = 65537;
  EXPECT_THROW(label_recording(o), ConfigError);
  EXPECT_FALSE(fs::exists(dir / "labels.csv"));
}

}  // namespace
}  // namespace actseq::pipeline
