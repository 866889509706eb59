// The raster options of issue #20 part 3: the forward-shifted crop and the lane layers (direction, turns, lane
// change, traffic light) each change exactly the pixels they should, and the paper's spec (configs/paper.json,
// configs/cpu.json) renders byte-identical rasters to the rasterizer before the options.
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/raster.hpp"
#include "raster_golden_scenes.hpp"
#include "raster_test_data.hpp"

namespace actseq::predictor {
namespace {

using test::target_only_sample;
using Pixels = std::vector<std::pair<int, int>>;
using C = RasterChannel;

float at(const std::vector<float>& out, const RasterSpec& spec, std::size_t frame, RasterChannel channel, int row,
         int col) {
  return out[layer_offset(spec, frame, channel) + static_cast<std::size_t>(row * spec.resolution_px + col)];
}

Pixels lit_pixels(const std::vector<float>& out, const RasterSpec& spec, std::size_t frame, RasterChannel channel) {
  Pixels lit;
  for (int row = 0; row < spec.resolution_px; ++row)
    for (int col = 0; col < spec.resolution_px; ++col)
      if (at(out, spec, frame, channel, row, col) != 0) lit.emplace_back(row, col);
  return lit;
}

Pixels column_pixels(int col, int first_row = 0, int last_row = 127) {
  Pixels pixels;
  for (int row = first_row; row <= last_row; ++row) pixels.emplace_back(row, col);
  return pixels;
}

std::vector<float> render(const RasterSpec& spec, const data::Sample& sample, const map::LaneGraph* lanes,
                          std::span<const LaneSignal> signals = {}) {
  const Rasterizer rasterizer(spec);
  std::vector<float> out(spec.floats_per_sample(), -7.0F);  // garbage: render must overwrite everything
  rasterizer.render(sample, lanes, 0.0, out, signals);
  return out;
}

// Two approach lanes to a junction at x = 100 (right-hand traffic, driving east) and an oncoming lane: the left lane
// may only turn left, the right one only go straight; a lane change between them is allowed; the oncoming lane
// starts at x = 100 (nothing leads into it in this map) and leads to no junction.
//
//   y=7.0   <========== oncoming ========== (x 100 -> 0)          jl: a left turn, (100, 3.5) -> (110, 13.5)
//   y=3.5   ========== left_only =========>  jl /
//   y=1.75  - - - - lane change allowed - -
//   y=0.0   ========== through ===========>  js =========> (120, 0)
//           x=0                            x=100
map::LaneGraph approach_with_turn_lane() {
  const auto line = [](geometry::Point a, geometry::Point b) {
    std::vector<geometry::Point> points;
    for (int i = 0; i <= 10; ++i) points.push_back(a + (b - a) * (i / 10.0));
    return points;
  };
  map::LaneGraphBuilder builder;
  map::LaneSpec left_only{.external_id = "left_only", .centerline = line({0, 3.5}, {100, 3.5}), .width_m = 3.5};
  left_only.successors = {"jl"};
  left_only.right_neighbour = "through";
  map::LaneSpec through{.external_id = "through", .centerline = line({0, 0}, {100, 0}), .width_m = 3.5};
  through.successors = {"js"};
  through.left_neighbour = "left_only";
  map::LaneSpec jl{.external_id = "jl", .centerline = line({100, 3.5}, {110, 13.5}), .width_m = 3.5};
  jl.turn = map::TurnDirection::left;
  jl.in_intersection = true;
  jl.predecessors = {"left_only"};
  map::LaneSpec js{.external_id = "js", .centerline = line({100, 0}, {120, 0}), .width_m = 3.5};
  js.in_intersection = true;
  js.predecessors = {"through"};
  map::LaneSpec oncoming{.external_id = "oncoming", .centerline = line({100, 7}, {0, 7}), .width_m = 3.5};
  for (map::LaneSpec* spec : {&left_only, &through, &jl, &js, &oncoming}) builder.add(*spec);
  return std::move(builder).build();
}

// The target drives east on `through` at (65, 0.2), 35 m before the junction. In the raster (128 px over 50 m,
// 2.56 px/m) the lanes run up at raster x = +0.2 (through, col 64), -3.3 (left_only, col 55), -6.8 (oncoming, col
// 46); the lane-change boundary at y = 1.75 is raster x = -1.55 (col 60).
data::Sample approaching_target() { return target_only_sample("approach", 10.0F, 0.0F, 65.0, 0.2); }

// The paper's 7 layers of two renders are equal (each option must leave them alone).
void expect_paper_layers_equal(const std::vector<float>& a, const RasterSpec& spec_a, const std::vector<float>& b,
                               const RasterSpec& spec_b) {
  for (std::size_t frame = 0; frame < raster_frame_count; ++frame)
    for (const RasterChannel channel : paper_raster_channels)
      EXPECT_EQ(lit_pixels(a, spec_a, frame, channel), lit_pixels(b, spec_b, frame, channel)) << to_string(channel);
}

TEST(RasterOptions, ThePaperSpecRendersTheSameBytesAsBeforeTheOptions) {
  // Hashes of the golden scenes rendered by the rasterizer of commit 065cf03 (before the options existed).
  RasterSpec paper;  // configs/paper.json: 128 px over 50 m
  EXPECT_EQ(test::golden_hash(paper), 9200103554324933387ULL);
  RasterSpec cpu;  // configs/cpu.json: 64 px over 50 m
  cpu.resolution_px = 64;
  EXPECT_EQ(test::golden_hash(cpu), 16815427510245045254ULL);
  cpu.groups.map = false;
  EXPECT_EQ(test::golden_hash(cpu), 589917540090807947ULL);
  // ... and the configs name that spec: the options are off in both.
  for (const char* name : {"paper", "cpu"}) {
    const ModelConfig config =
        read_model_config(std::filesystem::path(ACTSEQ_SOURCE_DIR) / "configs" / (std::string(name) + ".json"));
    EXPECT_EQ(config.raster_spec().forward_offset_m, 0.0) << name;
    EXPECT_EQ(config.raster_spec().lane_layers, LaneLayers{}) << name;
    EXPECT_EQ(config.raster_spec().channels_per_frame(), 7U) << name;
  }
}

TEST(RasterOptions, AForwardCropSeesTheLaneEnd35MetresAheadThatTheCentredCropDoesNot) {
  const map::LaneGraph map = approach_with_turn_lane();
  const data::Sample sample = approaching_target();
  const RasterSpec centred;
  RasterSpec forward;
  forward.forward_offset_m = 15;  // 40 m ahead, 10 m behind
  const std::vector<float> a = render(centred, sample, &map);
  const std::vector<float> b = render(forward, sample, &map);
  // Centred: the three lanes run through the whole square (it sees x 40..90).
  Pixels three_lines;
  for (int row = 0; row < 128; ++row)
    for (const int col : {46, 55, 64}) three_lines.emplace_back(row, col);
  EXPECT_EQ(lit_pixels(a, centred, 4, C::lanes), three_lines);
  EXPECT_EQ(lit_pixels(a, centred, 4, C::target), (Pixels{{64, 64}}));
  // Forward: the target sits 15 m below the centre (row 64 + 38.4); the oncoming lane starts 35 m ahead (row 102.4
  // - 89.6 = 12.8), so rows 6..11 of its column are empty (the left turn lane, bending away left beyond the
  // junction, crosses the column at rows 3..5).
  EXPECT_EQ(lit_pixels(b, forward, 4, C::target), (Pixels{{102, 64}}));
  const Pixels lanes = lit_pixels(b, forward, 4, C::lanes);
  for (int row = 0; row < 128; ++row) {
    const bool lit_46 = std::find(lanes.begin(), lanes.end(), std::pair(row, 46)) != lanes.end();
    if (row >= 6) {
      EXPECT_EQ(lit_46, row >= 12) << "row " << row;
    }
    EXPECT_TRUE(std::find(lanes.begin(), lanes.end(), std::pair(row, 64)) != lanes.end()) << "row " << row;
  }
  const auto left_of_turn_lane_in_top_rows = std::count_if(
      lanes.begin(), lanes.end(), [](const std::pair<int, int>& p) { return p.first < 12 && p.second < 55; });
  EXPECT_GT(left_of_turn_lane_in_top_rows, 10);
  EXPECT_EQ(at(b, forward, 0, C::target, 127, 64), 0.0F);  // 1.9 s back the target was 19 m behind: outside
  EXPECT_EQ(lit_pixels(a, centred, 0, C::target), (Pixels{{112, 64}}));
}

TEST(RasterOptions, TheDirectionLayersHoldEachLanesDrivingDirectionOnItsPixels) {
  const map::LaneGraph map = approach_with_turn_lane();
  RasterSpec spec;
  spec.forward_offset_m = 15;
  const RasterSpec paper_forward = spec;
  spec.lane_layers.direction = true;
  const std::vector<float> out = render(spec, approaching_target(), &map);
  expect_paper_layers_equal(out, spec, render(paper_forward, approaching_target(), &map), paper_forward);
  EXPECT_EQ(spec.channels_per_frame(), 9U);
  // Ahead (0, +1) on the lanes the target drives along, (0, -1) on the oncoming lane, 0 off the lanes.
  EXPECT_NEAR(at(out, spec, 4, C::lane_direction_x, 100, 64), 0.0F, 1e-6);
  EXPECT_FLOAT_EQ(at(out, spec, 4, C::lane_direction_y, 100, 64), 1.0F);
  EXPECT_FLOAT_EQ(at(out, spec, 4, C::lane_direction_y, 100, 55), 1.0F);
  EXPECT_FLOAT_EQ(at(out, spec, 4, C::lane_direction_y, 100, 46), -1.0F);
  EXPECT_EQ(at(out, spec, 4, C::lane_direction_y, 100, 50), 0.0F);
  // The left turn lane heads 45 degrees to the left: (-0.71, +0.71) on its pixels above the junction.
  EXPECT_NEAR(at(out, spec, 4, C::lane_direction_x, 5, 47), -std::numbers::sqrt2 / 2, 1e-5);
  EXPECT_NEAR(at(out, spec, 4, C::lane_direction_y, 5, 47), std::numbers::sqrt2 / 2, 1e-5);
  // The pixels with a direction are exactly the lane layer's (the same walk), in every frame.
  for (std::size_t frame = 0; frame < raster_frame_count; ++frame) {
    Pixels with_direction;
    for (int row = 0; row < 128; ++row)
      for (int col = 0; col < 128; ++col)
        if (at(out, spec, frame, C::lane_direction_x, row, col) != 0 ||
            at(out, spec, frame, C::lane_direction_y, row, col) != 0)
          with_direction.emplace_back(row, col);
    EXPECT_EQ(with_direction, lit_pixels(out, spec, frame, C::lanes)) << "frame " << frame;
  }
}

TEST(RasterOptions, TurnLayersMarkTheLeftOnlyLaneLeftAndTheThroughLaneStraight) {
  const map::LaneGraph map = approach_with_turn_lane();
  RasterSpec spec;
  spec.lane_layers.turns = true;
  const std::vector<float> out = render(spec, approaching_target(), &map);
  expect_paper_layers_equal(out, spec, render(RasterSpec{}, approaching_target(), &map), RasterSpec{});
  for (std::size_t frame = 0; frame < raster_frame_count; ++frame) {
    EXPECT_EQ(lit_pixels(out, spec, frame, C::turn_left), column_pixels(55)) << "frame " << frame;
    EXPECT_EQ(lit_pixels(out, spec, frame, C::turn_straight), column_pixels(64)) << "frame " << frame;
    EXPECT_TRUE(lit_pixels(out, spec, frame, C::turn_right).empty());  // the oncoming lane leads to no junction
  }
  // The junction lanes themselves, in a forward crop: the left turn's pixels beyond the junction are "turn left".
  spec.forward_offset_m = 15;
  const std::vector<float> forward = render(spec, approaching_target(), &map);
  const Pixels left = lit_pixels(forward, spec, 4, C::turn_left);
  EXPECT_TRUE(std::find(left.begin(), left.end(), std::pair(5, 47)) != left.end());
  const Pixels straight = lit_pixels(forward, spec, 4, C::turn_straight);
  EXPECT_EQ(straight, column_pixels(64, 0, 127));  // through, then js: one column up to the top
}

TEST(RasterOptions, TheLaneChangeLayerIsTheBoundaryBetweenNeighboursOnly) {
  const map::LaneGraph map = approach_with_turn_lane();
  RasterSpec spec;
  spec.lane_layers.lane_change = true;
  const std::vector<float> out = render(spec, approaching_target(), &map);
  expect_paper_layers_equal(out, spec, render(RasterSpec{}, approaching_target(), &map), RasterSpec{});
  // Both lanes draw their shared boundary at y = 1.75 (col 60); the oncoming lane has no neighbour: nothing beside it.
  for (std::size_t frame = 0; frame < raster_frame_count; ++frame)
    EXPECT_EQ(lit_pixels(out, spec, frame, C::lane_change), column_pixels(60)) << "frame " << frame;
}

TEST(RasterOptions, TheTrafficLightLayerDrawsGivenStatesPerFrameAndZerosWithoutThem) {
  const map::LaneGraph map = approach_with_turn_lane();
  RasterSpec spec;
  spec.forward_offset_m = 15;
  spec.lane_layers.traffic_lights = true;
  const map::LaneIndex left_turn = *map.find("jl");
  const map::LaneIndex straight = *map.find("js");
  const std::vector<LaneSignal> signals = {{19, left_turn, SignalState::stop}, {0, straight, SignalState::go}};
  const std::vector<float> out = render(spec, approaching_target(), &map, signals);
  // Frame 4 (step 19): the left turn shows red (+1) on its pixels; frame 0 (step 0): straight on is green (-1).
  EXPECT_FLOAT_EQ(at(out, spec, 4, C::traffic_light, 5, 47), 1.0F);
  const Pixels red = lit_pixels(out, spec, 4, C::traffic_light);
  EXPECT_GT(red.size(), 10U);
  for (const auto& [row, col] : red) EXPECT_FLOAT_EQ(at(out, spec, 4, C::traffic_light, row, col), 1.0F);
  EXPECT_FLOAT_EQ(at(out, spec, 0, C::traffic_light, 5, 64), -1.0F);
  EXPECT_EQ(at(out, spec, 0, C::traffic_light, 5, 47), 0.0F);
  for (const std::size_t frame : {1, 2, 3}) EXPECT_TRUE(lit_pixels(out, spec, frame, C::traffic_light).empty());
  // No recorded states (Argoverse, SUMO datasets from before signal records): zeros, "unknown", in every frame.
  const std::vector<float> none = render(spec, approaching_target(), &map);
  for (std::size_t frame = 0; frame < raster_frame_count; ++frame)
    EXPECT_TRUE(lit_pixels(none, spec, frame, C::traffic_light).empty());
  // A state for a step or lane that does not exist is the caller's broken input.
  const std::vector<LaneSignal> late = {{20, left_turn, SignalState::go}};
  EXPECT_THROW(render(spec, approaching_target(), &map, late), InputError);
  const std::vector<LaneSignal> unknown_lane = {{3, map::LaneIndex(99), SignalState::go}};
  EXPECT_THROW(render(spec, approaching_target(), &map, unknown_lane), InputError);
}

// A recorded signal timeline (data/signals.hpp) reaches the layer at the right frames. The sample's t0 is 10.0 s, so
// its frames (steps 0, 4, 9, 14, 19) are simulation steps 81, 85, 90, 95 and 100 at 0.1 s per step. The straight
// junction lane js is red from step 1 and turns green at step 93: its approach ("through", where the target drives)
// is stopped in frames 0-2 (+1) and may go in frames 3-4 (-1). The left turn jl is first recorded at step 86
// (unknown before: 0 in frames 0-1) with a minor green; the oncoming lane leads to no junction and has no row; a
// junction lane the map does not have is ignored; a signal that is off reads unknown.
TEST(RasterOptions, RecordedSignalStatesLightTheJunctionLanesAtTheirFrames) {
  const map::LaneGraph map = approach_with_turn_lane();
  data::SignalRecord record;
  record.step_length_s = 0.1;
  record.changes = {
      {1, "js", 'r'}, {1, "oncoming_is_not_signalled", 'r'}, {86, "jl", 'g'}, {93, "js", 'G'}, {97, "jl", 'O'}};
  const MapSignals signals = resolve_signals(record, map);
  ASSERT_EQ(signals.timeline.lane_ids(), (std::vector<std::string>{"jl", "js", "oncoming_is_not_signalled"}));
  EXPECT_EQ(signals.lanes[2], std::nullopt);
  std::vector<LaneSignal> states;
  sample_signals(approaching_target(), signals, 0.1, states);
  const map::LaneIndex js = *map.find("js");
  const map::LaneIndex jl = *map.find("jl");
  std::vector<std::tuple<std::size_t, std::size_t, SignalState>> got;
  for (const LaneSignal& s : states) got.emplace_back(s.step, s.lane.value(), s.state);
  std::vector<std::tuple<std::size_t, std::size_t, SignalState>> expected;
  for (std::size_t step = 0; step < 20; ++step) {  // observed step i is simulation step 81 + i
    if (81 + step >= 86 && 81 + step < 97) expected.emplace_back(step, jl.value(), SignalState::go);
    expected.emplace_back(step, js.value(), 81 + step < 93 ? SignalState::stop : SignalState::go);
  }
  EXPECT_EQ(got, expected);

  RasterSpec spec;
  spec.forward_offset_m = 15;  // the junction lanes in sight: rows 0..12 (js at col 64, jl from col 47)
  spec.lane_layers.traffic_lights = true;
  const std::vector<float> out = render(spec, approaching_target(), &map, states);
  for (const std::size_t frame : {0, 1, 2}) EXPECT_FLOAT_EQ(at(out, spec, frame, C::traffic_light, 5, 64), 1.0F);
  for (const std::size_t frame : {3, 4}) EXPECT_FLOAT_EQ(at(out, spec, frame, C::traffic_light, 5, 64), -1.0F);
  for (const std::size_t frame : {0, 1, 4}) EXPECT_EQ(at(out, spec, frame, C::traffic_light, 5, 47), 0.0F);
  for (const std::size_t frame : {2, 3}) EXPECT_FLOAT_EQ(at(out, spec, frame, C::traffic_light, 5, 47), -1.0F);
  // Nothing on the approach lanes themselves or the oncoming lane (rows below the junction, x < 100).
  for (std::size_t frame = 0; frame < raster_frame_count; ++frame)
    for (const auto& [row, col] : lit_pixels(out, spec, frame, C::traffic_light)) EXPECT_LE(row, 13) << frame;
}

TEST(RasterOptions, LaneLayersBelongToTheMapGroupAndTakeTheirDocumentedSlots) {
  const map::LaneGraph map = approach_with_turn_lane();
  RasterSpec spec;
  spec.lane_layers = {.direction = true, .turns = true, .lane_change = true, .traffic_lights = true};
  spec.groups.map = false;
  const std::vector<float> out = render(spec, approaching_target(), &map);
  for (const RasterChannel channel : spec.channels()) {
    if (channel != C::target && channel != C::target_vx && channel != C::target_vy) {
      EXPECT_TRUE(lit_pixels(out, spec, 4, channel).empty()) << to_string(channel);
    }
  }

  // Slots: the paper's 7, then the switched-on layers in the documented order.
  RasterSpec some;
  some.resolution_px = 8;
  some.lane_layers.turns = true;
  some.lane_layers.lane_change = true;
  const std::vector<RasterChannel> expected = {C::lanes,         C::target,     C::target_vx,  C::target_vy,
                                               C::others,        C::others_vx,  C::others_vy,  C::turn_left,
                                               C::turn_straight, C::turn_right, C::lane_change};
  EXPECT_EQ(some.channels(), expected);
  EXPECT_EQ(some.floats_per_sample(), 5U * 11U * 64U);
  EXPECT_EQ(layer_offset(some, 1, C::lane_change), 11U * 64U + 10U * 64U);
  EXPECT_EQ(layer_offset(some, 0, C::turn_left), 7U * 64U);
  EXPECT_THROW(layer_offset(some, 0, C::lane_direction_x), InternalError);
  EXPECT_THROW(layer_offset(some, 0, C::traffic_light), InternalError);
}

TEST(RasterOptions, TheConfigSwitchesEachOptionAndTheNetworkInputFollows) {
  const std::string text = R"({"name": "all", "raster": {"resolution_px": 64, "extent_m": 50,
      "forward_offset_m": 15, "lane_layers": {"direction": true, "turns": true, "lane_change": true}},
      "layers": [{"type": "conv2d", "channels": 4, "kernel": 3}]})";
  const ModelConfig config = parse_model_config(text, "all.json");
  EXPECT_EQ(config.raster_spec().forward_offset_m, 15.0);
  EXPECT_EQ(config.raster_spec().channels_per_frame(), 13U);
  EXPECT_EQ(config.shapes().front().channels, 4);
  EXPECT_EQ(parse_model_config(format_model_config(config), "again"), config);
  // Unknown keys and crops that lose the target are refused, naming the key.
  const auto error = [](const std::string& raster) {
    try {
      parse_model_config(R"({"raster": )" + raster + R"(, "layers": [{"type": "conv2d", "channels": 4}]})", "x.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error(R"({"lane_layers": {"turn": true}})").find("unknown key \"turn\""), std::string::npos);
  EXPECT_NE(error(R"({"forward_offset_m": 25})").find("raster.forward_offset_m"), std::string::npos);
  EXPECT_NE(error(R"({"forward_offset_m": -1})").find("raster.forward_offset_m"), std::string::npos);
  // The paper's config is written back without the new keys (its model folders keep their bytes).
  ModelConfig paper = config;
  paper.forward_offset_m = 0;
  paper.lane_layers = {};
  EXPECT_EQ(format_model_config(paper).find("lane_layers"), std::string::npos);
  EXPECT_EQ(format_model_config(paper).find("forward_offset_m"), std::string::npos);
}

TEST(RasterOptions, EachAblationConfigIsTheCpuConfigWithItsOneRasterOption) {
  const std::filesystem::path configs = std::filesystem::path(ACTSEQ_SOURCE_DIR) / "configs";
  const ModelConfig cpu = read_model_config(configs / "cpu.json");
  struct Row {
    const char* name;
    double forward_offset_m;
    LaneLayers lane_layers;
  };
  const std::vector<Row> rows = {
      {"cpu-forward", 15, {}},
      {"cpu-direction", 0, {.direction = true}},
      {"cpu-turns", 0, {.turns = true}},
      {"cpu-lane-change", 0, {.lane_change = true}},
      {"cpu-traffic-lights", 0, {.traffic_lights = true}},
      {"cpu-all", 15, {.direction = true, .turns = true, .lane_change = true}},
  };
  for (const Row& row : rows) {
    const ModelConfig config = read_model_config(configs / "ablation" / (std::string(row.name) + ".json"));
    EXPECT_EQ(config.name, row.name);
    EXPECT_EQ(config.forward_offset_m, row.forward_offset_m) << row.name;
    EXPECT_EQ(config.lane_layers, row.lane_layers) << row.name;
    ModelConfig back_to_cpu = config;
    back_to_cpu.name = cpu.name;
    back_to_cpu.forward_offset_m = 0;
    back_to_cpu.lane_layers = {};
    EXPECT_EQ(back_to_cpu, cpu) << row.name;
  }
}

}  // namespace
}  // namespace actseq::predictor
