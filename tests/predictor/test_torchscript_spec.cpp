// torchscript.json, the raster specification and output contract of a TorchScript model folder: what it reads into a
// RasterSpec, and the one-line refusals of a shape the rasterizer cannot draw (frames, layer order, partial groups).
#include <gtest/gtest.h>

#include <string>

#include "actseq/core/error.hpp"
#include "actseq/predictor/torchscript_spec.hpp"

namespace actseq::predictor {
namespace {

const std::string kPaperLayers = R"(["lanes", "target", "target vx", "target vy", "others", "others vx", "others vy"])";

std::string spec_text(const std::string& input_extra, const std::string& layers = kPaperLayers,
                      const std::string& frames = "[0, 4, 9, 14, 19]", const std::string& output = "\"logits\"") {
  return R"({"name": "mine", "input": {"resolution_px": 32, "extent_m": 40, "frames": )" + frames + R"(, "layers": )" +
         layers + input_extra + R"(}, "output": )" + output + "}";
}

std::string refusal(const std::string& text) {
  try {
    parse_torchscript_spec(text, "ts.json");
  } catch (const Error& e) {
    std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind("ts.json", 0), 0U) << what;
    return what;
  }
  ADD_FAILURE() << "accepted " << text;
  return {};
}

TEST(TorchScriptSpec, ReadsTheRasterAndTheOutputContract) {
  const TorchScriptSpec spec = parse_torchscript_spec(
      spec_text(R"(, "forward_offset_m": 10, "inputs": {"social": false})",
                R"(["lanes", "target", "target vx", "target vy", "others", "others vx", "others vy",
                    "turn left", "turn straight", "turn right", "lane change"])",
                "[0, 4, 9, 14, 19]", "\"probabilities\""),
      "ts.json");
  EXPECT_EQ(spec.name, "mine");
  EXPECT_EQ(spec.output, ModelOutput::probabilities);
  EXPECT_EQ(spec.raster.resolution_px, 32);
  EXPECT_EQ(spec.raster.extent_m, 40);
  EXPECT_EQ(spec.raster.forward_offset_m, 10);
  EXPECT_FALSE(spec.raster.groups.social);
  EXPECT_TRUE(spec.raster.groups.map);
  EXPECT_TRUE(spec.raster.lane_layers.turns);
  EXPECT_TRUE(spec.raster.lane_layers.lane_change);
  EXPECT_FALSE(spec.raster.lane_layers.direction);
  EXPECT_EQ(spec.raster.channels_per_frame(), 11U);
  EXPECT_EQ(parse_torchscript_spec(format_torchscript_spec(spec), "again"), spec);
}

TEST(TorchScriptSpec, AShapeTheRasterizerDoesNotDrawIsRefusedNamingTheKey) {
  EXPECT_NE(refusal(spec_text("", R"(["target", "lanes", "target vx", "target vy", "others", "others vx",
                                     "others vy"])"))
                .find("input.layers: the rasterizer draws these layers in this order: lanes, target, target vx"),
            std::string::npos);
  EXPECT_NE(refusal(spec_text("", R"(["lanes", "target", "target vx", "target vy", "others", "others vx",
                                     "others vy", "turn left"])"))
                .find("input.layers: the rasterizer draws"),
            std::string::npos);  // a group is whole or absent
  EXPECT_NE(refusal(spec_text("", R"(["lanes", "speed"])")).find("input.layers: unknown layer \"speed\""),
            std::string::npos);
  EXPECT_NE(refusal(spec_text("", kPaperLayers, "[0, 5, 10, 15, 19]"))
                .find("input.frames: the rasterizer draws the observed steps [0, 4, 9, 14, 19]"),
            std::string::npos);
  EXPECT_NE(refusal(spec_text("", kPaperLayers, "[19]")).find("input.frames"), std::string::npos);
  EXPECT_NE(refusal(spec_text("", kPaperLayers, "[0, 4, 9, 14, 19]", "\"scores\""))
                .find("output: expected \"logits\" or \"probabilities\""),
            std::string::npos);
  EXPECT_NE(refusal(spec_text(R"(, "channels": 7)")).find("input: unknown key \"channels\""), std::string::npos);
  EXPECT_NE(refusal(R"({"input": {"resolution_px": 32, "extent_m": 40, "frames": [0, 4, 9, 14, 19]},
                       "output": "logits"})")
                .find("input: \"layers\" is required"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"output": "logits"})").find("\"input\" is required"), std::string::npos);
  EXPECT_NE(refusal(spec_text(R"(, "forward_offset_m": 30)")).find("forward_offset_m"), std::string::npos);
  EXPECT_NE(refusal("[1, 2]").find("expected a JSON object"), std::string::npos);
  EXPECT_NE(refusal("{").find("not valid JSON"), std::string::npos);
}

}  // namespace
}  // namespace actseq::predictor
