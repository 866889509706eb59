// The rasterizer: agents land on the expected pixels with the expected values (before and after rotation), lanes are
// drawn where they are, switched-off groups are zero, and the map cache reads each map once.
#include <gtest/gtest.h>

#include <numbers>
#include <numeric>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/predictor/raster.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "raster_test_data.hpp"

namespace actseq::predictor {
namespace {

using test::other_agent;
using test::target_only_sample;

// 128 px over 50 m: 2.56 px per metre, the origin at the top-left corner of pixel (64, 64).
constexpr int kResolution = 128;

float at(const std::vector<float>& out, const RasterSpec& spec, std::size_t frame, RasterChannel channel, int row,
         int col) {
  return out[layer_offset(spec, frame, channel) + static_cast<std::size_t>(row * spec.resolution_px + col)];
}

// Pixels of one layer that are not zero, as (row, col).
std::vector<std::pair<int, int>> lit_pixels(const std::vector<float>& out, const RasterSpec& spec, std::size_t frame,
                                            RasterChannel channel) {
  std::vector<std::pair<int, int>> lit;
  for (int row = 0; row < spec.resolution_px; ++row)
    for (int col = 0; col < spec.resolution_px; ++col)
      if (at(out, spec, frame, channel, row, col) != 0) lit.emplace_back(row, col);
  return lit;
}

std::vector<float> render(const data::Sample& sample, const map::LaneGraph* lanes, double rotation_rad,
                          RasterSpec spec = {}) {
  const Rasterizer rasterizer(spec);
  std::vector<float> out(spec.floats_per_sample(), -7.0F);  // garbage: render must overwrite everything
  rasterizer.render(sample, lanes, rotation_rad, out);
  return out;
}

// The target drives east at 10 m/s; another car stands 10 m ahead of it and 3 m to its left, moving at (5, 2) m/s.
// In the raster the target's heading points up, so "ahead" is up and "left" is left:
//
//   row 38  . . O . . .      O: the other car at raster (x -3 m, y +10 m) -> column 64 - 7.68, row 64 - 25.6
//           . . . . . .
//   row 64  . . . T . .      T: the target at the origin, pixel (64, 64)
//             col 56 col 64
data::Sample eastbound_with_neighbour() {
  data::Sample s = target_only_sample("east", 10.0F, 0.0F);
  s.agents.push_back(other_agent("neighbour", 10.0F, 3.0F, 5.0F, 2.0F));
  return s;
}

TEST(Raster, TargetAndNeighbourLandOnTheirPixelsWithVelocitiesInTheRasterFrame) {
  const RasterSpec spec;
  const std::vector<float> out = render(eastbound_with_neighbour(), nullptr, 0.0);
  const std::size_t t0 = raster_frame_count - 1;
  using C = RasterChannel;
  EXPECT_EQ(lit_pixels(out, spec, t0, C::target), (std::vector<std::pair<int, int>>{{64, 64}}));
  EXPECT_NEAR(at(out, spec, t0, C::target_vx, 64, 64), 0.0F, 1e-6);
  EXPECT_FLOAT_EQ(at(out, spec, t0, C::target_vy, 64, 64), 1.0F);  // 10 m/s straight ahead, scale 10 m/s
  EXPECT_EQ(lit_pixels(out, spec, t0, C::others), (std::vector<std::pair<int, int>>{{38, 56}}));
  // (5, 2) m/s in the map frame is 2 m/s to the left and 5 m/s ahead in the raster frame.
  EXPECT_FLOAT_EQ(at(out, spec, t0, C::others_vx, 38, 56), -0.2F);
  EXPECT_FLOAT_EQ(at(out, spec, t0, C::others_vy, 38, 56), 0.5F);
  EXPECT_EQ(lit_pixels(out, spec, t0, C::others_vx).size(), 1U);
  EXPECT_TRUE(lit_pixels(out, spec, t0, C::lanes).empty());  // no map given

  // Frame 0 is step 0, 1.9 s before t0: the target was 19 m behind, 19 * 2.56 = 48.64 px below the centre.
  EXPECT_EQ(lit_pixels(out, spec, 0, C::target), (std::vector<std::pair<int, int>>{{112, 64}}));
  EXPECT_EQ(lit_pixels(out, spec, 0, C::others), (std::vector<std::pair<int, int>>{{38, 56}}));
}

TEST(Raster, TheAugmentationRotatesTheSceneCounterClockwiseAboutTheTarget) {
  const RasterSpec spec;
  const std::vector<float> out = render(eastbound_with_neighbour(), nullptr, std::numbers::pi / 2);
  const std::size_t t0 = raster_frame_count - 1;
  using C = RasterChannel;
  // Raster (-3, 10) turned by +90 degrees is (-10, -3): 10 m to the left, 3 m behind.
  EXPECT_EQ(lit_pixels(out, spec, t0, C::others), (std::vector<std::pair<int, int>>{{71, 38}}));
  EXPECT_FLOAT_EQ(at(out, spec, t0, C::others_vx, 71, 38), -0.5F);
  EXPECT_FLOAT_EQ(at(out, spec, t0, C::others_vy, 71, 38), -0.2F);
  EXPECT_EQ(lit_pixels(out, spec, t0, C::target), (std::vector<std::pair<int, int>>{{64, 64}}));
  EXPECT_NEAR(at(out, spec, t0, C::target_vx, 64, 64), -1.0F, 1e-6);  // the target now points left
  EXPECT_NEAR(at(out, spec, t0, C::target_vy, 64, 64), 0.0F, 1e-6);
}

TEST(Raster, ASouthboundTargetSeesTheSameSceneTurnedWithIt) {
  // Driving south (-y), "ahead" is -y and "left" is +x: the same neighbour 10 m ahead and 3 m left is at (3, -10).
  data::Sample s = target_only_sample("south", 0.0F, -10.0F);
  s.agents.push_back(other_agent("neighbour", 3.0F, -10.0F, 2.0F, -5.0F));
  const RasterSpec spec;
  const std::vector<float> out = render(s, nullptr, 0.0);
  const std::size_t t0 = raster_frame_count - 1;
  EXPECT_EQ(lit_pixels(out, spec, t0, RasterChannel::others), (std::vector<std::pair<int, int>>{{38, 56}}));
  EXPECT_NEAR(at(out, spec, t0, RasterChannel::others_vx, 38, 56), -0.2F, 1e-6);
  EXPECT_NEAR(at(out, spec, t0, RasterChannel::others_vy, 38, 56), 0.5F, 1e-6);
}

TEST(Raster, HeadingOfASlowTargetComesFromItsDisplacementAndOfAStandingOneIsZero) {
  data::Sample creeping = target_only_sample("creep", 0.0F, 0.3F);  // 0.3 m/s north: below the 0.5 m/s threshold
  for (std::size_t k = 0; k < 20; ++k)  // ... but it moved 1.9 m north over the observed steps
    creeping.agents[0].observed[k]->y_m = -0.1F * static_cast<float>(19 - k);
  EXPECT_NEAR(target_heading_rad(creeping), std::numbers::pi / 2, 1e-6);

  const data::Sample standing = target_only_sample("stand", 0.0F, 0.0F);
  EXPECT_EQ(target_heading_rad(standing), 0.0);
  EXPECT_NEAR(target_heading_rad(target_only_sample("west", -8.0F, 0.0F)), std::numbers::pi, 1e-9);
}

// The corridor turned by 30 degrees; a car waits on lane a1 (3.5 m left of a0), 50 m along it.
TEST(Raster, AStandingTargetTakesTheDirectionOfTheNearestLaneWhenTheMapIsOn) {
  const double turn = std::numbers::pi / 6;
  const map::LaneGraph corridor = test::three_lane_corridor(turn);
  const double x = 50.0 * std::cos(turn) - 3.4 * std::sin(turn);  // (50, 3.4) turned: 0.1 m right of lane a1
  const double y = 50.0 * std::sin(turn) + 3.4 * std::cos(turn);
  const data::Sample waiting = target_only_sample("wait", 0.0F, 0.0F, x, y);
  EXPECT_EQ(target_heading_rad(waiting), 0.0);  // no map: the map frame's +x
  EXPECT_NEAR(target_heading_rad(waiting, &corridor), turn, 1e-9);
  data::Sample far_from_lanes = waiting;
  far_from_lanes.origin_y_m += 20;  // 20 m off the corridor: no lane within 5 m
  EXPECT_EQ(target_heading_rad(far_from_lanes, &corridor), 0.0);

  // In the raster the lanes then run straight up: lane a1 0.1 m left of the target (column 63), a0 3.4 m right.
  RasterSpec spec;
  const std::vector<float> out = render(waiting, &corridor, 0.0, spec);
  for (const int row : {0, 40, 127}) {
    EXPECT_EQ(at(out, spec, 4, RasterChannel::lanes, row, 63), 1.0F) << "row " << row;
    EXPECT_EQ(at(out, spec, 4, RasterChannel::lanes, row, 72), 1.0F) << "row " << row;  // 64 + 3.4 * 2.56 = 72.7
  }
  // With the map group off the orientation must not come from the map either (an ablation without the map).
  spec.groups.map = false;
  data::Sample with_neighbour = waiting;
  with_neighbour.agents.push_back(other_agent("ahead", 10.0F, 0.0F, 0.0F, 0.0F));  // 10 m along the map's +x
  const std::vector<float> no_map = render(with_neighbour, &corridor, 0.0, spec);
  EXPECT_EQ(lit_pixels(no_map, spec, 4, RasterChannel::others), (std::vector<std::pair<int, int>>{{38, 64}}));
}

TEST(Raster, AgentsAbsentAtAStepOrOutsideTheSquareAreNotDrawn) {
  data::Sample s = target_only_sample("east", 10.0F, 0.0F);
  s.agents.push_back(other_agent("late", 10.0F, 3.0F, 0.0F, 0.0F, 10));  // present from step 10 on
  s.agents.push_back(other_agent("far", 30.0F, 0.0F, 0.0F, 0.0F));       // 30 m ahead: beyond 25 m
  s.agents.push_back(other_agent("edge", 0.0F, -24.9F, 0.0F, 0.0F));     // 24.9 m right: the last column
  const RasterSpec spec;
  const std::vector<float> out = render(s, nullptr, 0.0);
  using Pixels = std::vector<std::pair<int, int>>;
  for (std::size_t frame = 0; frame < raster_frame_count; ++frame) {
    const bool late_present = raster_frame_steps[frame] >= 10;
    EXPECT_EQ(lit_pixels(out, spec, frame, RasterChannel::others),
              late_present ? Pixels({{38, 56}, {64, 127}}) : Pixels({{64, 127}}))
        << "frame " << frame;
  }
}

// The three-lane corridor (lanes at y = 0, 3.5, 7, along +x), the target eastbound at (100, 0.2), 0.2 m left of the
// centre of lane 0:
//
//   col 46   col 55   col 64|          lanes 2, 1, 0 run up the raster at raster x = -6.8, -3.3, +0.2 m
//     |        |        |   |
//     |        |        T   |
TEST(Raster, LaneCenterlinesAreDrawnWhereTheLanesAreAndNowhereElse) {
  const map::LaneGraph corridor = test::three_lane_corridor();
  const data::Sample s = target_only_sample("east", 10.0F, 0.0F, 100.0, 0.2);
  const RasterSpec spec;
  const std::vector<float> out = render(s, &corridor, 0.0);
  std::vector<std::pair<int, int>> expected;
  for (int row = 0; row < kResolution; ++row)
    for (const int col : {46, 55, 64}) expected.emplace_back(row, col);
  EXPECT_EQ(lit_pixels(out, spec, 0, RasterChannel::lanes), expected);
  EXPECT_FLOAT_EQ(at(out, spec, 0, RasterChannel::lanes, 10, 46), 1.0F);
  for (std::size_t frame = 1; frame < raster_frame_count; ++frame)
    EXPECT_EQ(lit_pixels(out, spec, frame, RasterChannel::lanes), expected) << "frame " << frame;

  // Turned by +90 degrees the lanes run across: raster x = +0.2, -3.3, -6.8 become y = +0.2, -3.3, -6.8.
  const std::vector<float> turned = render(s, &corridor, std::numbers::pi / 2);
  expected.clear();
  for (const int row : {63, 72, 81})
    for (int col = 0; col < kResolution; ++col) expected.emplace_back(row, col);
  EXPECT_EQ(lit_pixels(turned, spec, 0, RasterChannel::lanes), expected);
}

TEST(Raster, LanesOutsideTheSquareAreNotDrawn) {
  const map::LaneGraph corridor = test::three_lane_corridor();
  // 40 m to the side of the corridor, looking along it: the lanes are 40-47 m away, beyond the 25 m half extent.
  const data::Sample s = target_only_sample("east", 10.0F, 0.0F, 100.0, 47.0);
  const std::vector<float> out = render(s, &corridor, 0.0);
  EXPECT_TRUE(lit_pixels(out, RasterSpec{}, 0, RasterChannel::lanes).empty());
}

TEST(Raster, ASwitchedOffGroupRendersAsZeros) {
  const map::LaneGraph corridor = test::three_lane_corridor();
  const data::Sample s = eastbound_with_neighbour();
  const auto layer_sum = [](const std::vector<float>& out, const RasterSpec& spec, RasterChannel channel) {
    double sum = 0;
    for (std::size_t frame = 0; frame < raster_frame_count; ++frame) {
      const auto begin = out.begin() + static_cast<std::ptrdiff_t>(layer_offset(spec, frame, channel));
      sum += std::accumulate(begin, begin + static_cast<std::ptrdiff_t>(spec.pixels_per_layer()), 0.0,
                             [](double a, float b) { return a + std::abs(b); });
    }
    return sum;
  };
  struct Case {
    InputGroups groups;
    std::vector<RasterChannel> zero;
    std::vector<RasterChannel> drawn;
  };
  using C = RasterChannel;
  const std::vector<Case> cases = {
      {{.target = true, .social = true, .map = false}, {C::lanes}, {C::target, C::target_vy, C::others, C::others_vx}},
      {{.target = false, .social = true, .map = true}, {C::target, C::target_vy}, {C::lanes, C::others}},
      {{.target = true, .social = false, .map = true}, {C::others, C::others_vx, C::others_vy}, {C::lanes, C::target}},
  };
  for (const Case& c : cases) {
    RasterSpec spec;
    spec.groups = c.groups;
    const std::vector<float> out = render(s, &corridor, 0.0, spec);
    for (const RasterChannel channel : c.zero) EXPECT_EQ(layer_sum(out, spec, channel), 0.0) << to_string(channel);
    for (const RasterChannel channel : c.drawn) EXPECT_GT(layer_sum(out, spec, channel), 0.0) << to_string(channel);
  }
}

TEST(Raster, OtherResolutionsScaleThePixelGrid) {
  RasterSpec spec;
  spec.resolution_px = 64;  // 1.28 px per metre: the neighbour at raster (-3, 10) is at column 28.16, row 19.2
  const std::vector<float> out = render(eastbound_with_neighbour(), nullptr, 0.0, spec);
  EXPECT_EQ(out.size(), 5U * 7U * 64U * 64U);
  EXPECT_EQ(lit_pixels(out, spec, 4, RasterChannel::others), (std::vector<std::pair<int, int>>{{19, 28}}));
  EXPECT_EQ(lit_pixels(out, spec, 4, RasterChannel::target), (std::vector<std::pair<int, int>>{{32, 32}}));
}

TEST(Raster, BadSpecsBuffersAndSamplesAreErrorsNamingTheProblem) {
  const auto message = [](const auto& action) {
    try {
      action();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  RasterSpec spec;
  spec.resolution_px = 4;
  EXPECT_NE(message([&] { spec.validate(); }).find("raster.resolution_px"), std::string::npos);
  spec = RasterSpec{};
  spec.extent_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message([&] { Rasterizer{spec}; }).find("raster.extent_m"), std::string::npos);
  spec = RasterSpec{};
  spec.velocity_scale_mps = 0;
  EXPECT_THROW(spec.validate(), ConfigError);

  const Rasterizer rasterizer{RasterSpec{}};
  std::vector<float> small(100);
  const data::Sample s = eastbound_with_neighbour();
  EXPECT_NE(message([&] { rasterizer.render(s, nullptr, 0.0, small); }).find("100 floats"), std::string::npos);
  std::vector<float> out(RasterSpec{}.floats_per_sample());
  data::Sample short_history = s;
  short_history.agents[1].observed.resize(12);
  EXPECT_NE(message([&] {
              rasterizer.render(short_history, nullptr, 0.0, out);
            }).find("agent neighbour has 12 observed steps"),
            std::string::npos);
  data::Sample bad_target = s;
  bad_target.target = 5;
  EXPECT_THROW(rasterizer.render(bad_target, nullptr, 0.0, out), InputError);
}

TEST(MapCache, ReadsEachMapOnceAndReportsAnUnknownKey) {
  const test::ScratchDir dir("raster_map_cache");
  test::write_corridor_dataset(dir.path(), {target_only_sample("east", 10.0F, 0.0F)});
  const data::DatasetReader reader(dir.path());
  MapCache cache(reader);
  const std::shared_ptr<const map::LaneGraph> first = cache.get("corridor.xml");
  EXPECT_EQ(first->size(), 6U);
  EXPECT_EQ(cache.get("corridor.xml").get(), first.get());
  EXPECT_THROW(cache.get("missing.xml"), InputError);
  EXPECT_THROW(cache.get("missing.xml"), InputError);  // again, not a null map
}

}  // namespace
}  // namespace actseq::predictor
