// dataset build --tracks: track CSV files on a SUMO net and on an Argoverse 2 map become samples whose labels are
// `actseq label`'s, bad rows are refused naming file and line, a resumed build gives the same bytes, and the split
// rule puts each file where --split / --one-split say.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/folder_lock.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/pipeline/dataset_build_tracks.hpp"
#include "actseq/pipeline/label_recording.hpp"
#include "dataset_build_fixtures.hpp"
#include "labeler_fixtures.hpp"

namespace actseq::pipeline {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kMaps = fs::path(TEST_DATA_DIR) / "maps";
const fs::path kSumoNet = kMaps / "small.net.xml";
const std::string kAv2Name = "log_map_archive_0a1b2c3d-test____MIA_city_4242.json";
constexpr double kSeconds = 4.9;  // 50 samples at 10 Hz: exactly one 5 s window, the whole track

data::Track drive(const map::LaneGraph& graph, const std::string& id, test::DriveSpec spec,
                  data::ObjectType type = data::ObjectType::others) {
  data::Track track = test::with_noise(test::drive(graph, spec), 0.05, static_cast<unsigned>(id.size() * 7 + 1));
  track.id = id;
  track.type = type;
  return track;
}

// tests/fixtures/maps/small.net.xml (drawn in tests/map/test_reader_sumo.cpp): 5 s tracks, one window each.
data::Scene sumo_scene(double t_first_s = 1000.0) {
  const map::LaneGraph graph = map::read_sumo_net(kSumoNet);
  data::Scene scene;
  scene.city = "SUMO";
  scene.tracks.push_back(drive(graph, "straight", {{"in_1", ":J_0_0", "out_0"}, 60, 10, kSeconds, 10, t_first_s}));
  scene.tracks.push_back(drive(graph, "left", {{"in_2", ":J_1_0", ":J_5_0", "north_0"}, 72, 7, kSeconds, 10, t_first_s},
                               data::ObjectType::agent));
  test::DriveSpec change{{"in_1"}, 10, 10, kSeconds, 10, t_first_s};
  change.lateral = test::ramp_lane_change(1.5, 3.0, 3.1);  // in_1 -> in_2, the lane to its left
  scene.tracks.push_back(drive(graph, "change", change));
  scene.tracks.push_back(drive(graph, "short", {{"in_1"}, 20, 10, 2, 10, t_first_s}));  // 2 s: no window
  return scene;
}

// tests/fixtures/maps/log_map_archive_0a1b2c3d-test____MIA_city_4242.json (drawn in test_reader_argoverse2.cpp).
data::Scene av2_scene() {
  const map::LaneGraph graph = map::read_argoverse2_json(kMaps / kAv2Name);
  data::Scene scene;
  scene.city = "MIA";
  scene.tracks.push_back(
      drive(graph, "through", {{"10", "20", "30"}, 5, 10, kSeconds, 10, 2000.0}, data::ObjectType::agent));
  scene.tracks.push_back(drive(graph, "right", {{"10", "22"}, 18, 4.5, kSeconds, 10, 2000.0}));
  return scene;
}

// `actseq label --agents all`'s ACTION column per track (label_recording is what the command runs).
std::map<std::string, std::vector<std::string>> actseq_label(const fs::path& map, const fs::path& csv,
                                                             const fs::path& dir) {
  LabelRecordingOptions o;
  o.map_path = map;
  o.tracks_path = csv;
  o.labels_path = dir / "labels.csv";
  o.agents = labeler::AgentSelection::all;
  label_recording(o);
  std::map<std::string, std::vector<std::string>> actions;
  std::istringstream rows(read_file(o.labels_path));
  std::string row;
  std::getline(rows, row);  // TRACK_ID,TIMESTAMP,X,Y,VX,VY,LANE_ID,ACTION,CONFIDENCE
  while (std::getline(rows, row)) {
    std::vector<std::string> cells;
    std::stringstream cell_stream(row);
    for (std::string cell; std::getline(cell_stream, cell, ',');) cells.push_back(cell);
    actions[cells.at(0)].push_back(cells.at(7));
  }
  return actions;
}

std::vector<data::Sample> samples_of(const data::DatasetReader& reader, const std::string& split) {
  std::vector<data::Sample> out;
  reader.for_each(split, [&](const data::Sample& s) { out.push_back(s); });
  return out;
}

// Every 5 s track is one window: its 30 future labels are the last 30 steps `actseq label` gives the whole track.
void expect_labels_of_actseq_label(const data::DatasetReader& reader, const std::string& split,
                                   const std::map<std::string, std::vector<std::string>>& expected,
                                   std::size_t expected_samples) {
  const std::vector<data::Sample> samples = samples_of(reader, split);
  ASSERT_EQ(samples.size(), expected_samples);
  std::size_t maneuvers = 0;
  for (const data::Sample& s : samples) {
    ASSERT_TRUE(expected.contains(s.target_id)) << s.target_id;
    const std::vector<std::string>& track = expected.at(s.target_id);
    ASSERT_GE(track.size(), s.future_labels.size());
    std::vector<std::string> future;
    for (const data::Action a : s.future_labels) {
      future.emplace_back(data::to_code(a));
      maneuvers += a != data::Action::cruise;
    }
    EXPECT_EQ(future, std::vector<std::string>(track.end() - static_cast<std::ptrdiff_t>(future.size()), track.end()))
        << s.target_id;
  }
  EXPECT_GT(maneuvers, 0u) << "the fixture should hold a turn or a lane change";
}

TracksBuildOptions options_for(std::vector<fs::path> tracks, fs::path map, fs::path out) {
  TracksBuildOptions o;
  o.tracks = std::move(tracks);
  o.map = std::move(map);
  o.out = std::move(out);
  o.threads = 2;
  return o;
}

TEST(DatasetBuildTracks, TracksOnASumoNetGetTheLabelsOfActseqLabel) {
  const test::ScratchDir dir("tracks_sumo");
  const fs::path csv = dir / "recording.csv";
  data::write_argoverse_csv(sumo_scene(), csv);
  TracksBuildOptions o = options_for({csv}, kSumoNet, dir / "dataset");
  o.only_split = "test";
  const TracksBuildSession session = run_tracks_build(o);

  EXPECT_EQ(session.build.map_formats, (std::map<std::string, std::string>{{"small.net.xml", "sumo"}}));
  const data::DatasetReader reader(dir / "dataset");
  EXPECT_EQ(reader.splits(), std::vector<std::string>{"test"});
  expect_labels_of_actseq_label(reader, "test", actseq_label(kSumoNet, csv, dir.path()), 3);  // "short": no window
  EXPECT_EQ(samples_of(reader, "test").front().map_key, "small.net.xml");
  EXPECT_TRUE(fs::exists(dir / "dataset" / "maps" / "small.net.xml"));
  EXPECT_TRUE(fs::exists(dir / "dataset" / "build_report.json"));
  EXPECT_TRUE(fs::exists(dir / "dataset" / "stats"));
  EXPECT_EQ(session.stats.splits.size(), 1u);
}

TEST(DatasetBuildTracks, TracksOnAnArgoverse2MapFolderGetTheLabelsOfActseqLabel) {
  const test::ScratchDir dir("tracks_av2");
  fs::create_directories(dir / "maps");
  fs::copy_file(kMaps / kAv2Name, dir / "maps" / kAv2Name);
  // A second map of the same city: the CSV takes the one named after it (its log id), not the city's.
  fs::copy_file(kMaps / kAv2Name, dir / "maps" / "log_map_archive_other-log____MIA_city_1.json");
  const fs::path csv = dir / "0a1b2c3d-test.csv";
  data::write_argoverse_csv(av2_scene(), csv);
  const TracksBuildSession session = run_tracks_build(options_for({csv}, dir / "maps", dir / "dataset"));

  EXPECT_EQ(session.build.map_formats, (std::map<std::string, std::string>{{kAv2Name, "argoverse2"}}));
  const data::DatasetReader reader(dir / "dataset");
  expect_labels_of_actseq_label(reader, "train", actseq_label(kMaps / kAv2Name, csv, dir.path()), 2);

  // Named after no map, and two maps of its city: the CSV has no map, and the error says which file.
  const fs::path stray = dir / "stray.csv";
  data::write_argoverse_csv(av2_scene(), stray);
  EXPECT_THAT([&] { run_tracks_build(options_for({stray}, dir / "maps", dir / "other")); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr(stray.string())));
  EXPECT_FALSE(fs::exists(dir / "other"));  // a failed first attempt leaves no folder
}

TEST(DatasetBuildTracks, ABadRowIsRefusedNamingFileAndLineAndTheFixedRerunResumes) {
  const test::ScratchDir dir("tracks_bad_row");
  std::vector<fs::path> files;
  for (int i = 1; i <= 3; ++i) {
    files.push_back(dir / (std::to_string(i) + ".csv"));
    data::write_argoverse_csv(sumo_scene(1000.0 + i), files.back());
  }
  const std::string good = read_file(files[1]);
  std::string bad = good;
  const std::size_t line_4 = [&] {
    std::size_t at = 0;
    for (int l = 1; l < 4; ++l) at = bad.find('\n', at) + 1;
    return at;
  }();
  bad.insert(line_4, "1001.5,straight,OTHERS,not-a-number,0,SUMO\n");  // becomes line 4
  write_file_atomically(files[1], bad);

  TracksBuildOptions o = options_for(files, kSumoNet, dir / "dataset");
  o.threads = 1;  // file 1 is built before file 2 fails
  EXPECT_THAT([&] { run_tracks_build(o); }, ::testing::ThrowsMessage<InputError>(HasSubstr(files[1].string() + ":4")));
  EXPECT_FALSE(fs::exists(dir / "dataset" / "manifest.json"));

  write_file_atomically(files[1], good);
  const TracksBuildSession resumed = run_tracks_build(o);
  EXPECT_EQ(resumed.build.units_built, 2u);  // file 1 was kept
  const TracksBuildSession fresh = run_tracks_build(options_for(files, kSumoNet, dir / "fresh"));
  EXPECT_EQ(resumed.build.manifest.content_hash, fresh.build.manifest.content_hash);

  // A file changed after its shard was written is built again, not kept stale.
  data::Scene fewer = sumo_scene(1001.0);
  fewer.tracks.resize(1);
  data::write_argoverse_csv(fewer, files[0]);
  const TracksBuildSession changed = run_tracks_build(o);
  EXPECT_EQ(changed.build.files_changed, 1u);
  EXPECT_EQ(changed.build.units_built, 1u);
  EXPECT_EQ(changed.build.manifest.splits.at(0).samples, fresh.build.manifest.splits.at(0).samples - 2);
}

// Everything but build_report.json (times, memory, load), for byte-identity checks.
std::vector<std::pair<std::string, std::string>> dataset_bytes(const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> out = test::folder_contents(dir);
  std::erase_if(out, [](const auto& file) { return file.first == "build_report.json"; });
  return out;
}

TEST(DatasetBuildTracks, AResumedBuildGivesTheSameBytesAndOtherOptionsAreRefused) {
  const test::ScratchDir dir("tracks_resume");
  std::vector<fs::path> files;
  for (int i = 1; i <= 4; ++i) {
    files.push_back(dir / ("log" + std::to_string(i) + ".csv"));
    data::write_argoverse_csv(sumo_scene(1000.0 + 10 * i), files.back());
  }
  TracksBuildOptions o = options_for(files, kSumoNet, dir / "dataset");
  o.split = {1, 1, 1};
  run_tracks_build(o);
  const auto first = dataset_bytes(dir / "dataset");

  // As if killed after two files: a shard and the manifest gone.
  fs::remove(dir / "dataset" / "manifest.json");
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir / "dataset"))
    if (e.path().filename() == "shard-000002.bin") {
      fs::remove(e.path());
      break;
    }
  o.threads = 1;
  const TracksBuildSession resumed = run_tracks_build(o);
  EXPECT_EQ(resumed.build.units_built, 1u);
  EXPECT_EQ(dataset_bytes(dir / "dataset"), first);

  TracksBuildOptions other = o;
  other.agents = labeler::AgentSelection::focal;
  EXPECT_THAT([&] { run_tracks_build(other); }, ::testing::ThrowsMessage<ConfigError>(HasSubstr("other options")));

  const FolderLock held(dir / "dataset");  // another build running in it
  EXPECT_THAT([&] { run_tracks_build(o); }, ::testing::ThrowsMessage<ConfigError>(HasSubstr("being built")));
}

// A second build started while the first holds the folder but has no shard yet is refused and touches nothing: the
// first build's lock, its recorded inputs and its maps stay. A build failing on a folder it made leaves no folder.
TEST(DatasetBuildTracks, ABuildRefusedByTheLockOfARunningBuildLeavesThatBuildsFolderAlone) {
  const test::ScratchDir dir("tracks_locked");
  const fs::path csv = dir / "1.csv";
  data::write_argoverse_csv(sumo_scene(), csv);
  const fs::path out = dir / "dataset";
  const FolderLock running(out);  // the first build, before its first shard
  fs::create_directories(out / ".inputs");
  fs::create_directories(out / "maps");
  write_file_atomically(out / ".inputs" / "unit-000000.txt", "1.csv|1|0\n");
  write_file_atomically(out / "maps" / "small.net.xml", read_file(kSumoNet));
  EXPECT_THAT([&] { run_tracks_build(options_for({csv}, kSumoNet, out)); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("being built")));
  EXPECT_TRUE(fs::exists(out / FolderLock::file_name));
  EXPECT_TRUE(fs::exists(out / ".inputs" / "unit-000000.txt"));
  EXPECT_TRUE(fs::exists(out / "maps" / "small.net.xml"));

  const fs::path bad = dir / "2.csv";
  write_file_atomically(bad, "TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\n1000.0,a,OTHERS,not-a-number,0,SUMO\n");
  EXPECT_THROW(run_tracks_build(options_for({bad}, kSumoNet, dir / "fresh")), InputError);
  EXPECT_FALSE(fs::exists(dir / "fresh"));
}

// A file edited in place to the same size (one digit) is built again on resume, as a fresh build of it would be.
TEST(DatasetBuildTracks, AFileEditedToTheSameSizeIsBuiltAgain) {
  const test::ScratchDir dir("tracks_same_size");
  std::vector<fs::path> files;
  for (int i = 1; i <= 2; ++i) {
    files.push_back(dir / (std::to_string(i) + ".csv"));
    data::write_argoverse_csv(sumo_scene(1000.0 + i), files.back());
  }
  TracksBuildOptions o = options_for(files, kSumoNet, dir / "dataset");
  const TracksBuildSession first = run_tracks_build(o);

  std::string csv = read_file(files[0]);
  const std::size_t row = csv.find('\n') + 1;
  std::size_t comma = row;
  for (int c = 0; c < 4; ++c) comma = csv.find(',', comma) + 1;
  char& digit = csv[comma - 2];  // the last digit of X in the first row
  ASSERT_TRUE(digit >= '0' && digit <= '9') << csv.substr(row, 80);
  const std::uintmax_t size = fs::file_size(files[0]);
  digit = digit == '9' ? '8' : static_cast<char>(digit + 1);
  write_file_atomically(files[0], csv);
  ASSERT_EQ(fs::file_size(files[0]), size);

  const TracksBuildSession resumed = run_tracks_build(o);
  EXPECT_EQ(resumed.build.files_changed, 1u);
  EXPECT_EQ(resumed.build.units_built, 1u);
  EXPECT_NE(resumed.build.manifest.content_hash, first.build.manifest.content_hash);
  const TracksBuildSession fresh = run_tracks_build(options_for(files, kSumoNet, dir / "fresh"));
  EXPECT_EQ(resumed.build.manifest.content_hash, fresh.build.manifest.content_hash);
}

TEST(DatasetBuildTracks, FilesAreSplitInSortedOrderByThePatternOrAllIntoOneSplit) {
  const test::ScratchDir dir("tracks_split");
  std::vector<fs::path> files;
  for (const int i : {10, 2, 7, 1, 3, 4, 5, 6, 9, 8, 11}) {  // any order given: 1.csv .. 11.csv by number
    files.push_back(dir / (std::to_string(i) + ".csv"));
    data::Scene scene = sumo_scene(1000.0 + i);
    scene.tracks.resize(1);  // "straight" only
    data::write_argoverse_csv(scene, files.back());
  }
  TracksBuildOptions o = options_for(files, kSumoNet, dir / "pattern");
  o.split = {2, 1, 1};
  run_tracks_build(o);
  const data::DatasetReader reader(dir / "pattern");
  std::map<std::string, std::vector<std::string>> scenes;
  for (const std::string& split : reader.splits())
    for (const data::Sample& s : samples_of(reader, split)) scenes[split].push_back(s.scene);
  using Names = std::vector<std::string>;
  EXPECT_EQ(scenes["train"], (Names{"1.csv", "2.csv", "5.csv", "6.csv", "9.csv", "10.csv"}));
  EXPECT_EQ(scenes["val"], (Names{"3.csv", "7.csv", "11.csv"}));
  EXPECT_EQ(scenes["test"], (Names{"4.csv", "8.csv"}));

  TracksBuildOptions one = options_for(files, kSumoNet, dir / "one");
  one.only_split = "held_out";
  one.agents = labeler::AgentSelection::focal;  // these files have no AGENT: counted, no sample
  run_tracks_build(one);
  const data::DatasetReader single(dir / "one");
  EXPECT_EQ(single.splits(), std::vector<std::string>{"held_out"});
  EXPECT_EQ(single.size("held_out"), 0u);
  EXPECT_EQ(single.manifest().splits.at(0).excluded.at("no AGENT track"), 11u);
}

}  // namespace
}  // namespace actseq::pipeline
