// The predictor's configuration file: strict reading, shapes through the layer table, the shipped configs.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/predictor/model_config.hpp"

namespace actseq::predictor {
namespace {

const std::string kTiny = R"({
  "name": "tiny",
  "raster": {"resolution_px": 16, "extent_m": 40, "inputs": {"target": true, "social": false, "map": true}},
  "layers": [{"type": "conv2d", "channels": 4, "kernel": 3, "stride": 2},
             {"type": "conv3d", "channels": 6, "kernel": 3, "kernel_t": 3},
             {"type": "maxpool2d"},
             {"type": "conv3d", "channels": 8, "kernel": 1, "kernel_t": 2}],
  "hidden": [12],
  "dropout": 0.25,
  "training": {"batch_size": 4, "epochs": 3, "epoch_samples": 40}
})";

TEST(ModelConfig, ReadsEveryKeyAndKeepsDefaultsOfTheRest) {
  const ModelConfig c = parse_model_config(kTiny, "tiny.json");
  EXPECT_EQ(c.name, "tiny");
  EXPECT_EQ(c.resolution_px, 16);
  EXPECT_DOUBLE_EQ(c.extent_m, 40);
  EXPECT_TRUE(c.inputs.target);
  EXPECT_FALSE(c.inputs.social);
  ASSERT_EQ(c.layers.size(), 4U);
  EXPECT_EQ(c.layers[0].stride, 2);
  EXPECT_EQ(c.layers[3].kernel_t, 2);
  EXPECT_EQ(c.hidden, std::vector<int>{12});
  EXPECT_DOUBLE_EQ(c.dropout, 0.25);
  EXPECT_EQ(c.training.epoch_samples, 40U);
  EXPECT_DOUBLE_EQ(c.training.learning_rate, 1e-4);  // the paper's default, not in the file
  EXPECT_EQ(c.raster_spec().resolution_px, 16);
  EXPECT_FALSE(c.raster_spec().groups.social);
}

TEST(ModelConfig, ShapesFollowStridesPoolsAndTemporalKernels) {
  const std::vector<FeatureShape> shapes = parse_model_config(kTiny, "tiny.json").shapes();
  ASSERT_EQ(shapes.size(), 4U);
  // 16 px, stride 2 -> 8; conv3d kernel_t 3: 5 frames -> 3; pool -> 4; conv3d kernel_t 2: 3 -> 2 frames
  EXPECT_EQ(shapes[0].height, 8);
  EXPECT_EQ(shapes[0].time, 5);
  EXPECT_EQ(shapes[1].time, 3);
  EXPECT_EQ(shapes[1].channels, 6);
  EXPECT_EQ(shapes[2].width, 4);
  EXPECT_EQ(shapes[3].time, 2);
  EXPECT_EQ(shapes[3].elements(), 8 * 2 * 4 * 4);
}

TEST(ModelConfig, FormatThenParseGivesTheSameConfig) {
  const ModelConfig c = parse_model_config(kTiny, "tiny.json");
  EXPECT_EQ(parse_model_config(format_model_config(c), "formatted"), c);
}

void expect_error_mentioning(const std::string& text, const std::string& needle) {
  try {
    parse_model_config(text, "bad.json");
    FAIL() << "accepted: " << text;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
  }
}

std::string with(const std::string& from, const std::string& to) {
  std::string text = kTiny;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(ModelConfig, RefusesTyposWrongTypesAndLayersThatDoNotFit) {
  expect_error_mentioning(with("\"dropout\"", "\"drop_out\""), "unknown key \"drop_out\"");
  expect_error_mentioning(with("\"epochs\": 3", "\"epochs\": 3, \"epochs\": 4"), "epochs");
  expect_error_mentioning(with("\"resolution_px\": 16", "\"resolution_px\": \"16\""), "resolution_px");
  expect_error_mentioning(with("\"resolution_px\": 16", "\"resolution_px\": 4"), "resolution_px");
  expect_error_mentioning(with("\"kernel\": 3, \"stride\"", "\"kernel\": 4, \"stride\""), "layers[0].kernel");
  expect_error_mentioning(with("\"type\": \"maxpool2d\"", "\"type\": \"avgpool\""), "avgpool");
  // 5 frames, kernel_t 3 -> 3 frames, then kernel_t 2 -> 2: a third temporal kernel of 3 no longer fits
  expect_error_mentioning(with("\"kernel_t\": 2}", "\"kernel_t\": 2}, {\"type\": \"conv3d\", \"channels\": 2}"),
                          "temporal kernel 3 is longer than the 2 frames left");
  expect_error_mentioning(with("\"dropout\": 0.25", "\"dropout\": 1.0"), "dropout");
  expect_error_mentioning(with("\"batch_size\": 4", "\"batch_size\": 0"), "training.batch_size");
  expect_error_mentioning("{\"name\": \"x\"}", "\"layers\"");
  expect_error_mentioning("{\"layers\": [", "not valid JSON");
}

// Integers that do not fit their field are refused, never wrapped: 4294967300 channels are not 4, 2^64 + 1 epochs
// are not 1; and a key the layer's type does not use is refused rather than dropped when the config is written back.
TEST(ModelConfig, RefusesIntegersThatWouldWrapAndKeysALayerDoesNotUse) {
  const auto expect_input_error = [](const std::string& text, const std::string& needle) {
    try {
      parse_model_config(text, "bad.json");
      FAIL() << "accepted: " << text;
    } catch (const InputError& e) {  // exit 3: a malformed file, not a bad value
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("bad.json: ", 0), 0U) << e.what();
    }
  };
  expect_input_error(with("\"channels\": 4,", "\"channels\": 4294967300,"),
                     "layers[0].channels: 4294967300 is out of range (at most 2147483647)");
  expect_input_error(with("\"channels\": 4,", "\"channels\": -4294967292,"), "layers[0].channels: -4294967292 is out");
  expect_input_error(with("\"hidden\": [12]", "\"hidden\": [4294967308]"), "config.hidden: 4294967308 is out");
  expect_input_error(with("\"epochs\": 3", "\"epochs\": 18446744073709551617"), "epochs");
  expect_input_error(with("\"epochs\": 3", "\"epochs\": -1"), "training.epochs: expected a non-negative integer");
  expect_input_error(with("{\"type\": \"maxpool2d\"}", "{\"type\": \"maxpool2d\", \"stride\": 2}"),
                     "layers[2]: a maxpool2d has no \"stride\"");
  expect_input_error(with("\"kernel\": 3, \"stride\": 2}", "\"kernel\": 3, \"stride\": 2, \"kernel_t\": 3}"),
                     "layers[0]: a conv2d has no \"kernel_t\"");
  // What the reader keeps is what the writer writes: nothing is lost on the way back.
  const ModelConfig c = parse_model_config(kTiny, "tiny.json");
  EXPECT_EQ(parse_model_config(format_model_config(c), "again.json"), c);
}

TEST(ModelConfig, TheShippedConfigsAreValid) {
  for (const char* name : {"paper.json", "cpu.json"}) {
    const ModelConfig c = read_model_config(std::string(ACTSEQ_SOURCE_DIR) + "/configs/" + name);
    EXPECT_FALSE(c.shapes().empty()) << name;
  }
  // And every config a committed result was made with still reads (no key the stricter reader refuses).
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::string(ACTSEQ_SOURCE_DIR) + "/results")) {
    if (entry.path().extension() != ".json" || entry.path().parent_path().filename() != "configs") continue;
    EXPECT_NO_THROW(read_model_config(entry.path())) << entry.path();
  }
  EXPECT_EQ(read_model_config(std::string(ACTSEQ_SOURCE_DIR) + "/configs/paper.json").resolution_px, 128);
}

}  // namespace
}  // namespace actseq::predictor
