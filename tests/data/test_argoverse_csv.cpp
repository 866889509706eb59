#include <fmt/format.h>
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <filesystem>
#include <optional>
#include <string>
#include <utility>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq::data {

namespace fs = std::filesystem;

// Three tracks over three 10 Hz steps, rows grouped by timestamp as in the Argoverse release.
constexpr std::string_view kSmallScene =
    "TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\n"
    "315969629.019691,00000000-0000-0000-0000-000000000000,AV,2548.293921,1249.042785,PIT\n"
    "315969629.019691,00000000-0000-0000-0000-000000031007,AGENT,2545.600000,1240.100000,PIT\n"
    "315969629.119691,00000000-0000-0000-0000-000000000000,AV,2548.893921,1249.542785,PIT\n"
    "315969629.119691,00000000-0000-0000-0000-000000031007,AGENT,2545.900000,1241.000000,PIT\n"
    "315969629.119691,00000000-0000-0000-0000-000000031008,OTHERS,2530.000000,1230.000000,PIT\n"
    "315969629.219691,00000000-0000-0000-0000-000000031007,AGENT,2546.200000,1241.900000,PIT\n";

std::string message_of(std::string_view text) {
  try {
    parse_argoverse_csv(text, "scene.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ArgoverseCsv, ReadsTracksInFirstAppearanceOrder) {
  const Scene scene = parse_argoverse_csv(kSmallScene, "scene.csv");
  EXPECT_EQ(scene.source, "scene.csv");
  EXPECT_EQ(scene.city, "PIT");
  ASSERT_EQ(scene.tracks.size(), 3u);
  EXPECT_EQ(scene.tracks[0].type, ObjectType::av);
  EXPECT_EQ(scene.tracks[1].id, "00000000-0000-0000-0000-000000031007");
  EXPECT_EQ(scene.tracks[1].type, ObjectType::agent);
  EXPECT_EQ(scene.tracks[2].type, ObjectType::others);
  ASSERT_EQ(scene.tracks[1].samples.size(), 3u);
  EXPECT_EQ(scene.tracks[1].samples[2].t_s, 315969629.219691);
  EXPECT_EQ(scene.tracks[1].samples[2].x_m, 2546.2);
  EXPECT_EQ(scene.tracks[1].samples[2].y_m, 1241.9);
  EXPECT_NEAR(scene.tracks[1].duration_s(), 0.2, 1e-6);
  EXPECT_EQ(scene.focal(), TrackIndex(1));
}

TEST(ArgoverseCsv, ColumnsInAnyOrderAndExtraColumnsIgnored) {
  const Scene scene = parse_argoverse_csv(
      "CITY_NAME,X,Y,SPEED,TRACK_ID,OBJECT_TYPE,TIMESTAMP\r\n"
      "MIA,1.5,-2.5,9.9,a,AGENT,10.0\r\n"
      "MIA,1.6,-2.4,9.9,a,AGENT,10.1\r\n"
      "\r\n",
      "reordered.csv");
  EXPECT_EQ(scene.city, "MIA");
  ASSERT_EQ(scene.tracks.size(), 1u);
  ASSERT_EQ(scene.tracks[0].samples.size(), 2u);
  EXPECT_EQ(scene.tracks[0].samples[0].t_s, 10.0);
  EXPECT_EQ(scene.tracks[0].samples[0].x_m, 1.5);
  EXPECT_EQ(scene.tracks[0].samples[0].y_m, -2.5);
}

TEST(ArgoverseCsv, LastLineWithoutNewlineIsRead) {
  const Scene scene = parse_argoverse_csv("TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\n1,a,AV,0,0,PIT", "x.csv");
  ASSERT_EQ(scene.tracks.size(), 1u);
  EXPECT_EQ(scene.tracks[0].samples.size(), 1u);
}

struct BrokenCase {
  std::string name;
  std::string text;
  std::string expected;  // substring of the message, starting with "scene.csv:<line>:" where a line is known
  friend void PrintTo(const BrokenCase& c, std::ostream* os) { *os << c.name; }
};

class BrokenCsv : public ::testing::TestWithParam<BrokenCase> {};

TEST_P(BrokenCsv, IsInputErrorNamingFileAndLine) {
  const std::string message = message_of(GetParam().text);
  EXPECT_NE(message.find(GetParam().expected), std::string::npos) << message;
}

const std::string kHeader = "TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\n";

INSTANTIATE_TEST_SUITE_P(
    ArgoverseCsv, BrokenCsv,
    ::testing::Values(
        BrokenCase{"Empty", "", "scene.csv: empty file"},
        BrokenCase{"OnlyWhitespace", " \n\n", "scene.csv: empty file"},
        BrokenCase{"HeaderOnly", kHeader, "scene.csv:1: no data rows"},
        BrokenCase{"MissingColumn", "TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,CITY_NAME\n1,a,AV,0,PIT\n",
                   "scene.csv:1: wrong header: missing column Y"},
        BrokenCase{"DataRowAsHeader", "1,a,AV,0,0,PIT\n", "scene.csv:1: wrong header: missing columns TIMESTAMP"},
        BrokenCase{"DuplicatedColumn", "TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,X,CITY_NAME\n",
                   "scene.csv:1: wrong header: column X appears twice"},
        BrokenCase{"TooFewFields", kHeader + "1,a,AV,0,0,PIT\n1.1,a,AV,0,0\n",
                   "scene.csv:3: wrong field count: 5 fields, the header has 6"},
        BrokenCase{"TooManyFields", kHeader + "1,a,AV,0,0,PIT,extra\n", "scene.csv:2: wrong field count: 7"},
        BrokenCase{"BadNumber", kHeader + "1,a,AV,12..5,0,PIT\n", "scene.csv:2: bad X value '12..5'"},
        BrokenCase{"EmptyNumber", kHeader + "1,a,AV,0,,PIT\n", "scene.csv:2: bad Y value ''"},
        BrokenCase{"NaN", kHeader + "1,a,AV,nan,0,PIT\n", "scene.csv:2: bad X value 'nan'"},
        BrokenCase{"Infinity", kHeader + "inf,a,AV,0,0,PIT\n", "scene.csv:2: bad TIMESTAMP value 'inf'"},
        BrokenCase{"Overflow", kHeader + "1,a,AV,0,1e999,PIT\n", "scene.csv:2: bad Y value '1e999'"},
        BrokenCase{"UnknownObjectType", kHeader + "1,a,CAR,0,0,PIT\n", "scene.csv:2: unknown OBJECT_TYPE 'CAR'"},
        BrokenCase{"EmptyTrackId", kHeader + "1,,AV,0,0,PIT\n", "scene.csv:2: empty TRACK_ID"},
        BrokenCase{"EmptyCity", kHeader + "1,a,AV,0,0,\n", "scene.csv:2: empty CITY_NAME"},
        BrokenCase{"DuplicatedRow", kHeader + "1,a,AV,0,0,PIT\n1,b,OTHERS,0,0,PIT\n1,a,AV,5,5,PIT\n",
                   "scene.csv:4: duplicated row for TRACK_ID a at TIMESTAMP 1"},
        BrokenCase{"DuplicateNotAdjacent", kHeader + "1,a,AV,0,0,PIT\n2,a,AV,0,0,PIT\n1,a,AV,0,0,PIT\n",
                   "scene.csv:4: duplicated row for TRACK_ID a at TIMESTAMP 1"},
        BrokenCase{"TimeGoesBack", kHeader + "1,a,AV,0,0,PIT\n2,a,AV,0,0,PIT\n1.5,a,AV,0,0,PIT\n",
                   "scene.csv:4: non-increasing TIMESTAMP 1.5 for TRACK_ID a"},
        BrokenCase{"TypeChanges", kHeader + "1,a,AV,0,0,PIT\n2,a,OTHERS,0,0,PIT\n",
                   "scene.csv:3: track a changes OBJECT_TYPE from AV to OTHERS"},
        BrokenCase{"MixedCity", kHeader + "1,a,AV,0,0,PIT\n1,b,AV,0,0,MIA\n",
                   "scene.csv:3: mixed CITY_NAME: 'MIA' here, 'PIT' on line 2"},
        BrokenCase{"InnerBlankLine", kHeader + "1,a,AV,0,0,PIT\n\n2,a,AV,0,0,PIT\n",
                   "scene.csv:3: empty line inside the data"},
        // A finite but absurd coordinate would overflow the smoother into NaN for the whole track.
        BrokenCase{"AbsurdX", kHeader + "1,a,AV,0,0,PIT\n2,a,AV,1e308,0,PIT\n",
                   "scene.csv:3: X value '1e308' is out of range (|X| <= 1e+09 m)"},
        BrokenCase{"AbsurdY", kHeader + "1,a,AV,0,-2e9,PIT\n", "scene.csv:2: Y value '-2e9' is out of range"},
        BrokenCase{"NanosecondTimestamp", kHeader + "1600000000000000000,a,AV,0,0,PIT\n",
                   "scene.csv:2: TIMESTAMP value '1600000000000000000' is out of range (seconds"},
        BrokenCase{"NulByte", kHeader + "1,a,AV,0,0,PIT\n" + std::string("2,a,AV,0\0,0,PIT\n", 16),
                   "scene.csv:3: a NUL byte: this is not a text CSV file"},
        BrokenCase{"SecondAgent", kHeader + "1,a,AGENT,0,0,PIT\n1,b,AV,0,0,PIT\n1,c,AGENT,0,0,PIT\n",
                   "scene.csv:4: a second AGENT track, c (track a is the AGENT since line 2)"}),
    [](const ::testing::TestParamInfo<BrokenCase>& info) { return info.param.name; });

TEST(ArgoverseCsv, CoordinatesUpToTheLimitAreRead) {
  const Scene scene = parse_argoverse_csv(kHeader + "1,a,AV,1e9,-1e9,PIT\n", "edge.csv");
  EXPECT_EQ(scene.tracks[0].samples[0].x_m, 1e9);
  EXPECT_EQ(scene.tracks[0].samples[0].y_m, -1e9);
}

// A file bigger than the reader's 1 MiB pieces: lines cross piece boundaries, CRLF endings; `tail` after the rows.
std::string many_rows(std::size_t rows, const std::string& tail) {
  std::string text = "TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\r\n";
  for (std::size_t i = 0; i < rows; ++i)
    text += fmt::format("{}.{},track-{},{},{}.25,-{}.5,PIT\r\n", 100 + i / 7, i % 7 * 10, i % 7,
                        i % 7 == 0 ? "AGENT" : "OTHERS", i, i);
  return text + tail;
}

TEST(ArgoverseCsv, FileReadInPiecesEqualsTextParsed) {
  const test::ScratchDir dir;
  const std::string text = many_rows(40000, "\r\n\n");  // about 1.9 MB, then trailing blank lines
  ASSERT_GT(text.size(), std::size_t{3} << 19);
  write_file_atomically(dir / "big.csv", text);
  const Scene read = read_argoverse_csv(dir / "big.csv");
  const Scene parsed = parse_argoverse_csv(text, (dir / "big.csv").string());
  ASSERT_EQ(read.tracks.size(), 7u);
  ASSERT_EQ(parsed.tracks.size(), 7u);
  for (std::size_t t = 0; t < 7; ++t) {
    EXPECT_EQ(read.tracks[t].id, parsed.tracks[t].id);
    EXPECT_EQ(read.tracks[t].type, parsed.tracks[t].type);
    ASSERT_EQ(read.tracks[t].samples.size(), parsed.tracks[t].samples.size());
    for (std::size_t k = 0; k < read.tracks[t].samples.size(); ++k) {
      EXPECT_EQ(read.tracks[t].samples[k].t_s, parsed.tracks[t].samples[k].t_s);
      EXPECT_EQ(read.tracks[t].samples[k].x_m, parsed.tracks[t].samples[k].x_m);
    }
  }
  EXPECT_EQ(read.tracks[0].type, ObjectType::agent);
  EXPECT_EQ(read.tracks[3].samples.back().x_m, 39994.25);
}

TEST(ArgoverseCsv, BinaryDataIsRefusedAtItsFirstMegabytesNotReadWhole) {
  // 24 MiB of NUL bytes and no newline (a disk image given as CSV): refused at the line limit (4 MiB), before the
  // reader grows a buffer for the whole file; and a NUL inside a text file is refused on its line.
  const test::ScratchDir dir;
  write_file_atomically(dir / "zeros.csv", std::string(std::size_t{24} << 20, '\0'));
  try {
    read_argoverse_csv(dir / "zeros.csv");
    FAIL() << "binary data read as CSV";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("zeros.csv:1: a line of over 4 MiB: this is not a track CSV file"),
              std::string::npos)
        << e.what();
  }
  write_file_atomically(dir / "nul.csv", many_rows(40000, "") + std::string("5,a,AV,0\0,0,PIT\n", 16));
  try {
    read_argoverse_csv(dir / "nul.csv");
    FAIL() << "a NUL byte accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a NUL byte"), std::string::npos) << e.what();
  }
}

TEST(ArgoverseCsv, ErrorFarIntoAFileNamesItsLine) {
  const test::ScratchDir dir;
  // Header, 30,000 rows, then a bad row on line 30,002, past the first pieces; then a blank line inside the data.
  write_file_atomically(dir / "bad_row.csv", many_rows(30000, "1e400,track-1,OTHERS,0,0,PIT\n"));
  write_file_atomically(dir / "blank.csv", many_rows(30000, "\n5000,track-1,OTHERS,0,0,PIT"));
  const auto message_of_file = [](const fs::path& path) -> std::string {
    try {
      read_argoverse_csv(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  const std::string bad_row = message_of_file(dir / "bad_row.csv");
  EXPECT_NE(bad_row.find("bad_row.csv:30002: bad TIMESTAMP value '1e400'"), std::string::npos) << bad_row;
  const std::string blank = message_of_file(dir / "blank.csv");
  EXPECT_NE(blank.find("blank.csv:30002: empty line inside the data"), std::string::npos) << blank;
}

// The parallel path (pieces parsed on several threads, merged in file order) must give the serial reader's scene,
// and give up on anything the serial reader would report, so that every message stays the serial one.
void expect_same_scene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.city, b.city);
  ASSERT_EQ(a.tracks.size(), b.tracks.size());
  for (std::size_t t = 0; t < a.tracks.size(); ++t) {
    EXPECT_EQ(a.tracks[t].id, b.tracks[t].id);
    EXPECT_EQ(a.tracks[t].type, b.tracks[t].type);
    ASSERT_EQ(a.tracks[t].samples.size(), b.tracks[t].samples.size()) << a.tracks[t].id;
    for (std::size_t k = 0; k < a.tracks[t].samples.size(); ++k) {
      EXPECT_EQ(a.tracks[t].samples[k].t_s, b.tracks[t].samples[k].t_s);
      EXPECT_EQ(a.tracks[t].samples[k].x_m, b.tracks[t].samples[k].x_m);
      EXPECT_EQ(a.tracks[t].samples[k].y_m, b.tracks[t].samples[k].y_m);
    }
  }
}

TEST(ArgoverseCsvInPieces, EqualsTheSerialReadWithLinesAndTracksAcrossPieces) {
  const test::ScratchDir dir;
  // CRLF rows; then rows under a BOM, columns in another order, an extra column and no newline at the end.
  std::string reordered =
      "\xEF\xBB\xBF"
      "CITY_NAME,X,EXTRA,Y,TRACK_ID,OBJECT_TYPE,TIMESTAMP\n";
  for (std::size_t i = 0; i < 20000; ++i)
    reordered += fmt::format("MIA,{}.5,e,-{},veh-{},{},{}.{}\n", i, i, i % 11, i % 11 == 3 ? "AGENT" : "AV",
                             1000 + i / 11, i % 11);
  reordered.pop_back();  // the last line has no newline
  for (const auto& [name, text] : {std::pair{"crlf.csv", many_rows(40000, "")}, std::pair{"bom.csv", reordered}}) {
    SCOPED_TRACE(name);
    write_file_atomically(dir / name, text);
    for (const std::size_t piece_bytes : {std::size_t{64}, std::size_t{4096}, std::size_t{1} << 20}) {
      SCOPED_TRACE(piece_bytes);
      tbb::task_arena arena(2);
      const std::optional<Scene> pieces =
          arena.execute([&] { return detail::read_argoverse_csv_in_pieces(dir / name, piece_bytes); });
      ASSERT_TRUE(pieces.has_value());  // the parallel path took this plain file
      expect_same_scene(*pieces, parse_argoverse_csv(text, (dir / name).string()));
    }
  }
}

struct PieceCase {
  const char* name;
  std::string tail;  // after 100,000 good rows (line 100,002 on), far past the first pieces
};

class ArgoverseCsvInPiecesGivesUp : public ::testing::TestWithParam<PieceCase> {};

// Each tail breaks a rule across pieces (or is legal but not plain): the parallel path gives up, and
// read_argoverse_csv, which takes the parallel path for a file this big, says exactly what the serial reader says.
TEST_P(ArgoverseCsvInPiecesGivesUp, AndTheReadEqualsTheSerialOne) {
  const test::ScratchDir dir;
  const std::string text = many_rows(100000, GetParam().tail);
  ASSERT_GT(text.size(), std::size_t{4} << 20);  // over read_argoverse_csv's threshold for the parallel path
  const fs::path path = dir / "big.csv";
  write_file_atomically(path, text);
  std::string serial_error, read_error;
  std::optional<Scene> serial, read;
  try {
    serial = parse_argoverse_csv(text, path.string());
  } catch (const InputError& e) {
    serial_error = e.what();
  }
  tbb::task_arena arena(2);
  // Small pieces put the tail inside a piece with rows of its track (the checks within a piece decide): the
  // parallel path gives up. A first piece of exactly the good rows makes the tail a piece of its own (the checks
  // across pieces decide): the parallel path gives up, or, for a legal tail, may take it and give the same scene.
  for (const std::size_t piece_bytes : {std::size_t{4096}, text.size() - GetParam().tail.size()}) {
    SCOPED_TRACE(piece_bytes);
    const std::optional<Scene> pieces =
        arena.execute([&] { return detail::read_argoverse_csv_in_pieces(path, piece_bytes); });
    if (piece_bytes == 4096) EXPECT_FALSE(pieces.has_value());
    if (pieces) {
      ASSERT_TRUE(serial.has_value()) << "the parallel path took a file the serial reader refuses: " << serial_error;
      expect_same_scene(*pieces, *serial);
    }
  }
  arena.execute([&] {
    try {
      read = read_argoverse_csv(path);
    } catch (const InputError& e) {
      read_error = e.what();
    }
  });
  EXPECT_EQ(read_error, serial_error);
  ASSERT_EQ(read.has_value(), serial.has_value());
  if (read) expect_same_scene(*read, *serial);
}

INSTANTIATE_TEST_SUITE_P(
    Tails, ArgoverseCsvInPiecesGivesUp,
    ::testing::Values(
        PieceCase{"EarlierTimestampOfATrackFromAnotherPiece", "5000,track-1,OTHERS,0,0,PIT\n"},
        PieceCase{"DuplicateOfARowInTheFirstPiece", "100.10,track-1,OTHERS,0,0,PIT\n"},
        PieceCase{"OutOfOrderWithinAPiece",
                  "90000,track-1,OTHERS,0,0,PIT\n90002,track-1,OTHERS,0,0,PIT\n90001,track-1,OTHERS,0,0,PIT\n"},
        PieceCase{"SecondAgentInALaterPiece", "90000,track-new,AGENT,0,0,PIT\n"},
        PieceCase{"TypeChangeAcrossPieces", "90000,track-1,AV,0,0,PIT\n"},
        PieceCase{"OtherCityInALaterPiece", "90000,track-1,OTHERS,0,0,MIA\n"},
        PieceCase{"BadNumber", "90000,track-1,OTHERS,abc,0,PIT\n"},
        PieceCase{"BlankLineInsideTheData", "\n90000,track-1,OTHERS,0,0,PIT\n"},
        PieceCase{"LegalTrailingBlankLines", "\r\n\n"},
        PieceCase{"LegalLineLongerThanAPiece", "90000,track-" + std::string(10000, 'x') + ",OTHERS,0,0,PIT\n"}),
    [](const ::testing::TestParamInfo<PieceCase>& info) { return info.param.name; });

TEST(ArgoverseCsv, MissingFileIsIoError) { EXPECT_THROW(read_argoverse_csv("/nonexistent/actseq/scene.csv"), IoError); }

Scene scene_with_unsorted_rows() {
  Scene scene;
  scene.source = "built in test";
  scene.city = "MIA";
  // Track b starts before track a, but a is first in the track order.
  scene.tracks.push_back({"a", ObjectType::agent, {{315969629.119691, 1.0, 2.0}, {315969629.219691, 1.25, 2.5}}});
  scene.tracks.push_back({"b", ObjectType::others, {{315969629.019691, -3.0, 4.0}, {315969629.119691, -3.5, 4.5}}});
  return scene;
}

TEST(ArgoverseCsv, WriterSortsByTimestampThenTrackOrder) {
  EXPECT_EQ(format_argoverse_csv(scene_with_unsorted_rows()),
            "TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\n"
            "315969629.019691,b,OTHERS,-3.000000,4.000000,MIA\n"
            "315969629.119691,a,AGENT,1.000000,2.000000,MIA\n"
            "315969629.119691,b,OTHERS,-3.500000,4.500000,MIA\n"
            "315969629.219691,a,AGENT,1.250000,2.500000,MIA\n");
}

TEST(ArgoverseCsv, RoundTripKeepsMicrosecondTimestampsExactly) {
  const Scene original = parse_argoverse_csv(kSmallScene, "scene.csv");
  const std::string written = format_argoverse_csv(original);
  EXPECT_EQ(written, kSmallScene);  // the input already is in writer layout
  const Scene again = parse_argoverse_csv(written, "again.csv");
  ASSERT_EQ(again.tracks.size(), original.tracks.size());
  for (std::size_t i = 0; i < original.tracks.size(); ++i) {
    EXPECT_EQ(again.tracks[i].id, original.tracks[i].id);
    EXPECT_EQ(again.tracks[i].type, original.tracks[i].type);
    ASSERT_EQ(again.tracks[i].samples.size(), original.tracks[i].samples.size());
    for (std::size_t k = 0; k < original.tracks[i].samples.size(); ++k) {
      EXPECT_EQ(again.tracks[i].samples[k].t_s, original.tracks[i].samples[k].t_s);  // bit-exact
      EXPECT_NEAR(again.tracks[i].samples[k].x_m, original.tracks[i].samples[k].x_m, 5e-7);
      EXPECT_NEAR(again.tracks[i].samples[k].y_m, original.tracks[i].samples[k].y_m, 5e-7);
    }
  }
}

TEST(ArgoverseCsv, WriteToFileIsAtomicAndReadsBack) {
  const test::ScratchDir dir("csv");
  const fs::path path = dir / "out.csv";
  write_argoverse_csv(scene_with_unsorted_rows(), path);
  const Scene back = read_argoverse_csv(path);
  EXPECT_EQ(back.source, path.string());
  ASSERT_EQ(back.tracks.size(), 2u);
  EXPECT_EQ(back.tracks[0].id, "b");  // first to appear in the time-sorted file
  EXPECT_EQ(back.tracks[1].samples[1].t_s, 315969629.219691);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);  // no temp file left
}

TEST(ArgoverseCsv, WriterRefusesScenesItCannotRepresent) {
  Scene comma_id = scene_with_unsorted_rows();
  comma_id.tracks[0].id = "a,b";
  EXPECT_THROW(format_argoverse_csv(comma_id), InputError);
  Scene no_city = scene_with_unsorted_rows();
  no_city.city.clear();
  EXPECT_THROW(format_argoverse_csv(no_city), InputError);
  Scene empty_track = scene_with_unsorted_rows();
  empty_track.tracks[1].samples.clear();
  EXPECT_THROW(format_argoverse_csv(empty_track), InputError);
  Scene same_ids = scene_with_unsorted_rows();
  same_ids.tracks[1].id = "a";
  EXPECT_THROW(format_argoverse_csv(same_ids), InputError);
  Scene backwards = scene_with_unsorted_rows();
  std::swap(backwards.tracks[0].samples[0], backwards.tracks[0].samples[1]);
  EXPECT_THROW(format_argoverse_csv(backwards), InputError);
}

}  // namespace actseq::data
