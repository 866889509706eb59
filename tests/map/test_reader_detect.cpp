// Map format detection by content (not by file name), and validation of the reader options.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::map {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

const std::filesystem::path kMaps = std::filesystem::path(TEST_DATA_DIR) / "maps";

class DetectFormat : public ::testing::Test {
 protected:
  // Writes `text` to a file whose name says nothing about its format.
  std::filesystem::path file(const std::string& text) {
    const auto path = dir_ / ("map" + std::to_string(count_++) + ".dat");
    write_file_atomically(path, text);
    return path;
  }

 private:
  test::ScratchDir dir_{"detect"};
  int count_ = 0;
};

TEST_F(DetectFormat, FixturesByContent) {
  EXPECT_EQ(detect_map_format(kMaps / "small.net.xml"), MapFormat::sumo_net);
  EXPECT_EQ(detect_map_format(kMaps / "pruned_argoverse_PIT_99999_vector_map.xml"), MapFormat::argoverse1);
  EXPECT_EQ(detect_map_format(kMaps / "log_map_archive_0a1b2c3d-test____MIA_city_4242.json"), MapFormat::argoverse2);
  // Renamed: the content still decides.
  EXPECT_EQ(detect_map_format(file(read_file(kMaps / "small.net.xml"))), MapFormat::sumo_net);
  EXPECT_EQ(detect_map_format(file(read_file(kMaps / "log_map_archive_0a1b2c3d-test____MIA_city_4242.json"))),
            MapFormat::argoverse2);
}

TEST_F(DetectFormat, SkipsDeclarationsCommentsAndByteOrderMark) {
  EXPECT_EQ(detect_map_format(file("\xEF\xBB\xBF<?xml version=\"1.0\"?>\n<!-- a comment with <net> -->\n"
                                   "<!DOCTYPE x>\n<ArgoverseVectorMap></ArgoverseVectorMap>")),
            MapFormat::argoverse1);
  EXPECT_EQ(detect_map_format(file("  \n<net version=\"1.9\"/>")), MapFormat::sumo_net);
  EXPECT_EQ(
      detect_map_format(file("{\"drivable_areas\": {\"1\": [1, {\"lane_segments\": 2}]}, \"lane_segments\": {}}")),
      MapFormat::argoverse2);
}

TEST_F(DetectFormat, UnknownContentNamesTheFile) {
  const auto unknown_xml = file("<?xml version=\"1.0\"?>\n<osm version=\"0.6\"></osm>");
  EXPECT_THAT([&] { detect_map_format(unknown_xml); },
              ThrowsMessage<InputError>(AllOf(HasSubstr(unknown_xml.string()), HasSubstr("<osm>"))));
  const auto other_json = file("{\"drivable_areas\": {\"lane_segments\": {}}}");  // not at the top level
  EXPECT_THAT([&] { detect_map_format(other_json); },
              ThrowsMessage<InputError>(AllOf(HasSubstr(other_json.string()), HasSubstr("unknown map format"))));
  const auto empty = file("");
  EXPECT_THAT([&] { detect_map_format(empty); },
              ThrowsMessage<InputError>(AllOf(HasSubstr(empty.string()), HasSubstr("empty file"))));
  const auto csv = file("TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\n");
  EXPECT_THAT([&] { read_map(csv); }, ThrowsMessage<InputError>(HasSubstr(csv.string())));
  EXPECT_THROW(detect_map_format(kMaps / "does_not_exist.json"), IoError);
}

TEST_F(DetectFormat, ReadMapReportsTheReadersError) {
  const auto broken = file("{\"lane_segments\": {\"5\": {\"id\": 5,\n");
  EXPECT_THAT([&] { read_map(broken); },
              ThrowsMessage<InputError>(AllOf(HasSubstr(broken.string() + ":2:"), HasSubstr("invalid JSON"))));
}

TEST(MapFormatNames, AreStable) {
  EXPECT_EQ(to_string(MapFormat::sumo_net), "sumo");
  EXPECT_EQ(to_string(MapFormat::argoverse1), "argoverse1");
  EXPECT_EQ(to_string(MapFormat::argoverse2), "argoverse2");
}

TEST(MapFormatNames, CityFromArgoverseFileNames) {
  EXPECT_EQ(argoverse_city_from_filename("/data/pruned_argoverse_MIA_10316_vector_map.xml"), "MIA");
  EXPECT_EQ(argoverse_city_from_filename("log_map_archive_00a6ffc1-6ce9-3bc3-a060-6006e9893a1a____PIT_city_31785.json"),
            "PIT");
  EXPECT_EQ(argoverse_city_from_filename("grid.net.xml"), "");
  EXPECT_EQ(argoverse_city_from_filename("my_map.json"), "");
}

TEST(MapReadOptions, ValidateRejectsNonsense) {
  EXPECT_NO_THROW(MapReadOptions{}.validate());
  MapReadOptions options;
  options.av2_turn_threshold_deg = 160;  // above the u-turn threshold
  EXPECT_THROW(options.validate(), ConfigError);
  options = {};
  options.av2_uturn_threshold_deg = 200;
  EXPECT_THROW(options.validate(), ConfigError);
  options = {};
  options.av2_centerline_points = 1;
  EXPECT_THROW(options.validate(), ConfigError);
  options = {};
  options.default_width_m = 0;
  EXPECT_THROW(options.validate(), ConfigError);
  options.default_width_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(parse_argoverse1_xml("<ArgoverseVectorMap/>", "x.xml", options), ConfigError);
}

}  // namespace
}  // namespace actseq::map
