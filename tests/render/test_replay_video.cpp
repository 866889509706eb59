#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/render/action_colours.hpp"
#include "actseq/render/replay_video.hpp"
#include "actseq/test/map_builders.hpp"
#include "render_test_helpers.hpp"

namespace actseq::render {

namespace fs = std::filesystem;
using data::Action;
using geometry::Point;
using test::colour_at;
using test::colour_distance;

// The 3-lane corridor of map_builders.hpp (lanes 3.5 m wide, left is +y), with the ego in the middle lane:
//
//   y=7.0   a2 =====[ahead: predicts lr, truly c]======> b2
//   y=3.5   a1 ==[ego]=====================> b1
//   y=0.0   a0 ===========[behind: no prediction yet]==> b0
//           x=0                  x=100                  x=200
class ReplayFrames : public ::testing::Test {
 protected:
  map::LaneGraph graph = actseq::test::three_lane_corridor();
  fs::path dir = fs::path(::testing::TempDir()) /
                 ("replay_video_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));

  void SetUp() override {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  static ReplayVehicle car(std::string id, Point centre) {
    ReplayVehicle v;
    v.id = std::move(id);
    v.centre = centre;
    v.heading_rad = 0.0;  // along +x
    return v;
  }

  static ReplayFrame frame_at(double time_s, double ego_x) {
    ReplayFrame frame;
    frame.time_s = time_s;
    ReplayVehicle ego = car("ego", Point(ego_x, 3.5));
    ego.is_ego = true;
    ego.predicted = Action::cruise;
    ego.truth = Action::cruise;
    ReplayVehicle ahead = car("ahead", Point(ego_x + 12, 7.0));
    ahead.is_neighbour = true;
    ahead.predicted = Action::change_right;
    ahead.truth = Action::cruise;
    ahead.predicted_sequence = "lr,c";
    ahead.true_sequence = "c";
    ahead.class_probability = {0.3, 0.0, 0.0, 0.05, 0.9};
    ReplayVehicle behind = car("behind", Point(ego_x - 15, 0.0));
    behind.is_neighbour = true;
    frame.vehicles = {ego, ahead, behind};
    return frame;
  }

  // 20 m from the ego to the map area's edge: vehicles are large enough to probe their fill and ring.
  static ReplayVideoOptions close_up() {
    ReplayVideoOptions options;
    options.view = FollowEgoView{20.0};
    return options;
  }

  static ReplayVideoOptions small_video() {
    ReplayVideoOptions options;
    options.frame_size = {640, 360};
    options.panel_width_px = 240;
    options.notice = [](const std::string&) {};
    return options;
  }

  static std::vector<ReplayFrame> frames(std::size_t count) {
    std::vector<ReplayFrame> out;
    for (std::size_t i = 0; i < count; ++i) out.push_back(frame_at(0.1 * static_cast<double>(i), 20.0 + 1.5 * i));
    return out;
  }

  // Pixels of `colour` (exactly) in the neighbour panel, with the lowest row they reach.
  struct PanelPixels {
    int count = 0;
    int lowest_row = -1;
  };
  static PanelPixels panel_pixels(const Canvas& canvas, const ReplayVideoOptions& options, Colour colour) {
    PanelPixels found;
    for (int row = 0; row < canvas.height_px(); ++row)
      for (int column = canvas.width_px() - options.panel_width_px; column < canvas.width_px(); ++column)
        if (canvas.pixel(column, row) == colour) {
          ++found.count;
          found.lowest_row = row;
        }
    return found;
  }
};

TEST_F(ReplayFrames, FillShowsThePredictedActionAndTheRingTheTrueOne) {
  const Canvas canvas = draw_replay_frame(graph, frame_at(3.0, 50.0), close_up());
  // The car ahead predicts a change right but truly cruises: purple fill, bluish-green ring 0.5 m wide beside it.
  EXPECT_EQ(colour_at(canvas, Point(62, 7.0)), action_colour(Action::change_right));
  EXPECT_EQ(colour_at(canvas, Point(62, 7.0 + 0.9 + 0.25)), action_colour(Action::cruise));
  EXPECT_EQ(colour_at(canvas, Point(62 - 2.25 - 0.25, 7.0)), action_colour(Action::cruise));
  // No prediction yet: grey, and no ring without a known truth (the road shows right beside it).
  EXPECT_EQ(colour_at(canvas, Point(35, 0.0)), action_colour(std::nullopt));
  EXPECT_GT(colour_distance(colour_at(canvas, Point(35, 0.9 + 0.25)), action_colour(Action::cruise)), 60);
}

TEST_F(ReplayFrames, TheEgoIsOutlinedInBlackAndStaysInTheMiddleOfTheMap) {
  const ReplayVideoOptions options = close_up();
  // The second frame is 130 m further on, beyond the cached background, which must be redrawn around the ego.
  for (const double ego_x : {20.0, 150.0}) {
    const Canvas canvas = draw_replay_frame(graph, frame_at(0.0, ego_x), options);
    const PixelPoint middle{0.5 * (options.frame_size.width - options.panel_width_px), 0.5 * options.frame_size.height};
    const Point ego_in_picture = canvas.to_world(middle);
    EXPECT_NEAR(ego_in_picture.x(), ego_x, 0.1);
    EXPECT_NEAR(ego_in_picture.y(), 3.5, 0.1);
    EXPECT_EQ(colour_at(canvas, Point(ego_x, 3.5)), action_colour(Action::cruise));
    // Outside the 0.5 m truth ring, a black outline marks the ego.
    EXPECT_EQ(colour_at(canvas, Point(ego_x, 3.5 + 0.9 + 0.5 + 0.06)), palette::black);
    // The lanes are drawn around it: the road surface 1.2 m off the lane a2/b2's centerline.
    EXPECT_EQ(colour_at(canvas, Point(ego_x - 8, 7.0 + 1.2)), palette::light_grey);
  }
  // The same through the writer, whose background is cached: frame 2 needs a new one, 130 m further on.
  ReplayVideoOptions png = options;
  png.force_png_frames = true;
  ReplayVideoWriter writer(dir / "replay.mp4", graph, png);
  writer.add(frame_at(0.0, 20.0));
  writer.add(frame_at(0.1, 150.0));
  writer.finish();
  const cv::Mat second = cv::imread((dir / "frames" / "frame_000002.png").string());
  ASSERT_FALSE(second.empty());
  const int middle_column = (options.frame_size.width - options.panel_width_px) / 2;
  const cv::Vec3b ego_pixel = second.at<cv::Vec3b>(options.frame_size.height / 2, middle_column);
  const Colour cruise = action_colour(Action::cruise);
  EXPECT_EQ(ego_pixel, cv::Vec3b(cruise.b, cruise.g, cruise.r));
  // 1.2 m off the top lane's centerline, 8 m behind the ego: road surface, so the new background has the lanes.
  const cv::Vec3b road = second.at<cv::Vec3b>(options.frame_size.height / 2 - static_cast<int>(std::lround(4.7 * 18)),
                                              middle_column - 8 * 18);
  EXPECT_EQ(road, cv::Vec3b(palette::light_grey.b, palette::light_grey.g, palette::light_grey.r));
}

TEST_F(ReplayFrames, ProbabilityBarsGrowWithTheProbabilityNearestNeighbourFirst) {
  const ReplayVideoOptions options = close_up();
  ReplayFrame frame = frame_at(0.0, 50.0);
  const Colour purple = action_colour(Action::change_right);
  const int legend_only = panel_pixels(draw_replay_frame(
                                           graph,
                                           [&] {
                                             ReplayFrame f = frame;
                                             f.vehicles[1].class_probability[4] = 0.0;
                                             return f;
                                           }(),
                                           options),
                                       options, purple)
                              .count;
  const int low = panel_pixels(draw_replay_frame(
                                   graph,
                                   [&] {
                                     ReplayFrame f = frame;
                                     f.vehicles[1].class_probability[4] = 0.2;
                                     return f;
                                   }(),
                                   options),
                               options, purple)
                      .count;
  const int high = panel_pixels(draw_replay_frame(graph, frame, options), options, purple).count;
  EXPECT_GT(low, legend_only);
  EXPECT_GT(high - legend_only, 3 * (low - legend_only));  // p 0.9 vs 0.2

  // Two neighbours: the one 8 m away (certain of a left turn) gets the row above the one 30 m away (a right turn).
  ReplayVehicle near_car = car("near", Point(58, 3.5));
  near_car.is_neighbour = true;
  near_car.predicted = Action::turn_left;
  near_car.class_probability = {0, 1, 0, 0, 0};
  ReplayVehicle far_car = car("far", Point(80, 3.5));
  far_car.is_neighbour = true;
  far_car.predicted = Action::turn_right;
  far_car.class_probability = {0, 0, 1, 0, 0};
  frame.vehicles = {frame.vehicles[0], far_car, near_car};
  const Canvas two = draw_replay_frame(graph, frame, options);
  EXPECT_LT(panel_pixels(two, options, action_colour(Action::turn_left)).lowest_row,
            panel_pixels(two, options, action_colour(Action::turn_right)).lowest_row);
}

TEST_F(ReplayFrames, WritesAnMp4WithEveryFrameAndReportsProgress) {
  ReplayVideoOptions options = small_video();
  std::vector<std::pair<std::size_t, std::size_t>> progress;
  options.progress = [&](std::size_t done, std::size_t total) { progress.emplace_back(done, total); };
  const fs::path video = dir / "replay.mp4";
  const ReplayVideoResult result = render_replay_video(video, graph, frames(12), options);
  ASSERT_NE(result.codec, "png") << "OpenCV opens an MP4 codec on this machine (libopencv-videoio with FFmpeg)";
  EXPECT_EQ(result.path, video);
  EXPECT_EQ(result.frame_count, 12U);
  cv::VideoCapture capture(video.string());
  ASSERT_TRUE(capture.isOpened());
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_COUNT), 12);
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_WIDTH), 640);
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_HEIGHT), 360);
  ASSERT_EQ(progress.size(), 12U);
  EXPECT_EQ(progress.front(), std::make_pair(std::size_t{1}, std::size_t{12}));
  EXPECT_EQ(progress.back(), std::make_pair(std::size_t{12}, std::size_t{12}));
  // Nothing but the video is left in the folder (no temporary, no frames folder).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST_F(ReplayFrames, WithoutACodecWritesNumberedPngFramesReplacingOlderOnes) {
  ReplayVideoOptions options = small_video();
  options.force_png_frames = true;
  fs::create_directories(dir / "frames");
  std::ofstream(dir / "frames" / "frame_000099.png") << "from an older, longer run";
  const ReplayVideoResult result = render_replay_video(dir / "replay.mp4", graph, frames(3), options);
  EXPECT_EQ(result.codec, "png");
  EXPECT_EQ(result.path, dir / "frames");
  EXPECT_EQ(result.frame_count, 3U);
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir / "frames")) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"frame_000001.png", "frame_000002.png", "frame_000003.png"}));
  const cv::Mat first = cv::imread((dir / "frames" / "frame_000001.png").string());
  EXPECT_EQ(first.cols, 640);
  EXPECT_EQ(first.rows, 360);
  EXPECT_FALSE(fs::exists(dir / "replay.mp4"));
}

TEST_F(ReplayFrames, RefusesAnOutputThatIsNotARegularFile) {
  fs::create_directories(dir / "replay.mp4");
  EXPECT_THROW(ReplayVideoWriter(dir / "replay.mp4", graph, small_video()), IoError);
  ReplayVideoOptions png = small_video();
  png.force_png_frames = true;
  std::ofstream(dir / "frames") << "a file where the frames folder goes";
  EXPECT_THROW(ReplayVideoWriter(dir / "video.mp4", graph, png), IoError);
}

TEST_F(ReplayFrames, AnUnfinishedVideoLeavesNothingBehind) {
  {
    ReplayVideoWriter writer(dir / "replay.mp4", graph, small_video());
    writer.add(frame_at(0.0, 20.0));
    writer.add(frame_at(0.1, 21.0));
  }
  EXPECT_TRUE(fs::is_empty(dir));
  ReplayVideoWriter empty(dir / "replay.mp4", graph, small_video());
  EXPECT_THROW(empty.finish(), ConfigError);  // a video of no frames is a caller's mistake, not an empty file
  EXPECT_FALSE(fs::exists(dir / "replay.mp4"));
  ReplayVideoWriter finished(dir / "replay.mp4", graph, small_video());
  finished.add(frame_at(0.0, 20.0));
  finished.finish();
  EXPECT_THROW(finished.add(frame_at(0.1, 21.0)), InternalError);  // the replay calling it wrongly: a bug
  EXPECT_THROW(finished.finish(), InternalError);
}

TEST_F(ReplayFrames, BadOptionsAndVehiclesAreErrors) {
  ReplayVideoOptions odd = small_video();
  odd.frame_size = {641, 360};  // encoders need even sides
  EXPECT_THROW(draw_replay_frame(graph, frame_at(0, 20), odd), ConfigError);
  ReplayVideoOptions no_radius = small_video();
  no_radius.view = FollowEgoView{0.0};
  EXPECT_THROW(draw_replay_frame(graph, frame_at(0, 20), no_radius), ConfigError);
  ReplayFrame lost = frame_at(0, 20);
  lost.vehicles[1].centre.x() = std::nan("");
  try {
    draw_replay_frame(graph, lost, small_video());
    FAIL() << "a vehicle at NaN was drawn";
  } catch (const GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find("ahead"), std::string::npos) << e.what();
  }
}

TEST_F(ReplayFrames, AFixedViewShowsItsBoxWhereverTheEgoIs) {
  ReplayVideoOptions options = small_video();
  options.view = FixedView{graph.bounds()};
  const Canvas canvas = draw_replay_frame(graph, frame_at(0.0, 150.0), options);
  // The whole 200 m corridor fits the 400 px map area: both ends and the ego far from the centre are in it.
  const PixelPoint start = canvas.to_pixel(Point(0, 3.5));
  const PixelPoint end = canvas.to_pixel(Point(200, 3.5));
  EXPECT_GE(start.x, 0);
  EXPECT_LE(end.x, options.frame_size.width - options.panel_width_px);
  EXPECT_EQ(colour_at(canvas, Point(162, 7.0)), action_colour(Action::change_right));
}

TEST(ProgressBar, ShowsTheShareDone) {
  EXPECT_EQ(format_progress_bar(5, 20, "frames", 10), "[##--------]  25% 5/20 frames");
  EXPECT_EQ(format_progress_bar(20, 20, "frames", 4), "[####] 100% 20/20 frames");
  EXPECT_EQ(format_progress_bar(7, 0), "7 frames");
}

}  // namespace actseq::render
