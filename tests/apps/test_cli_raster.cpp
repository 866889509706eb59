// `actseq raster`, run as a user runs it: the PNG grid of a sample, and one-line errors for a bad sample or split.
#include <gtest/gtest.h>

#include <fstream>

#include "cli_runner.hpp"
#include "raster_test_data.hpp"

namespace actseq {
namespace {

using test::run_actseq;

class CliRaster : public ::testing::Test {
 protected:
  void SetUp() override {
    data::Sample first = test::target_only_sample("scene-0", 10.0F, 0.0F, 100.0, 0.2);
    first.agents.push_back(test::other_agent("neighbour", 10.0F, 3.5F, 9.0F, 0.0F));
    test::write_corridor_dataset(dir_ / "ds", {first, test::target_only_sample("scene-1", 0.0F, 8.0F, 50.0, 3.5)});
  }
  std::string dataset() const { return (dir_ / "ds").string(); }
  test::ScratchDir dir_{"cli_raster"};
};

TEST_F(CliRaster, WritesTheGridOfASample) {
  const std::string png = (dir_ / "sample.png").string();
  const test::CliResult run = run_actseq("raster --data " + dataset() + " --sample 1 --rotation-deg 5 --out " + png);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("wrote " + png + " (scene-1/target@10.000 of train, 1 agents, 128 x 128 px)"),
            std::string::npos)
      << run.out;
  // 7 layer columns and 5 frame rows of 256 px cells (128 px zoomed 2x), labels and legend around them.
  EXPECT_EQ(test::png_size(png), (std::pair<std::uint32_t, std::uint32_t>{2104, 1510}));

  const test::CliResult small = run_actseq("raster --data " + dataset() + " --sample 0 --resolution 64 --out " + png);
  ASSERT_EQ(small.exit_code, 0) << small.err;
  EXPECT_EQ(test::png_size(png).first, 16U + 210U + 7U * (192U + 10U) + 16U);  // 64 px zoomed 3x
}

TEST_F(CliRaster, AConfigDrawsItsRasterWithTheLaneLayersAsExtraColumns) {
  const std::filesystem::path config = dir_ / "all.json";
  std::ofstream(config) << R"({"name": "all", "raster": {"resolution_px": 64, "extent_m": 50, "forward_offset_m": 15,
      "lane_layers": {"direction": true, "turns": true, "lane_change": true}},
      "layers": [{"type": "conv2d", "channels": 4, "kernel": 3}]})";
  const std::string png = (dir_ / "all.png").string();
  const test::CliResult run =
      run_actseq("raster --data " + dataset() + " --sample 0 --config " + config.string() + " --out " + png);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("64 x 64 px"), std::string::npos) << run.out;
  // 13 layer columns: the paper's 7, direction x/y, turn left/straight/right, lane change (64 px zoomed 3x).
  EXPECT_EQ(test::png_size(png).first, 16U + 210U + 13U * (192U + 10U) + 16U);
  // The config names the resolution: --resolution beside it is a usage error.
  const test::CliResult both = run_actseq("raster --data " + dataset() + " --sample 0 --config " + config.string() +
                                          " --resolution 32 --out " + png);
  EXPECT_NE(both.exit_code, 0);
  EXPECT_NE(both.err.find("--resolution"), std::string::npos) << both.err;
}

// configs/ablation/cpu-traffic-lights.json on a dataset that records no signal states (as every non-SUMO one): the
// picture is drawn (its traffic light column zeros) and the command says once why.
TEST_F(CliRaster, ATrafficLightConfigOnADatasetWithoutSignalsSaysSoOnce) {
  const std::string config = std::string(ACTSEQ_SOURCE_DIR) + "/configs/ablation/cpu-traffic-lights.json";
  const std::string png = (dir_ / "lights.png").string();
  const test::CliResult run =
      run_actseq("raster --data " + dataset() + " --sample 0 --config " + config + " --out " + png);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string note = "actseq: note: dataset " + dataset() + " records no traffic-light states";
  ASSERT_NE(run.err.find(note), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find(note, run.err.find(note) + 1), std::string::npos) << run.err;  // once
  EXPECT_EQ(run.out.find("signal states"), std::string::npos) << run.out;
  EXPECT_EQ(test::png_size(png).first, 16U + 210U + 8U * (192U + 10U) + 16U);  // the paper's 7 + traffic light
  // The paper's config draws no traffic lights: no note.
  const test::CliResult plain = run_actseq("raster --data " + dataset() + " --sample 0 --out " + png);
  EXPECT_EQ(plain.err.find("traffic-light"), std::string::npos) << plain.err;
}

TEST_F(CliRaster, ASampleOutOfRangeIsOneLineWithTheValidRange) {
  const test::CliResult run =
      run_actseq("raster --data " + dataset() + " --sample 2 --out " + (dir_ / "x.png").string());
  EXPECT_EQ(run.exit_code, 2);
  ASSERT_EQ(run.err_lines().size(), 1U) << run.err;
  EXPECT_NE(run.err.find("--sample 2: split 'train' has 2 samples (0..1)"), std::string::npos) << run.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "x.png"));
}

TEST_F(CliRaster, AnUnknownSplitIsOneLineNamingTheSplits) {
  const test::CliResult run =
      run_actseq("raster --data " + dataset() + " --split test --sample 0 --out " + (dir_ / "x.png").string());
  EXPECT_EQ(run.exit_code, 2);
  ASSERT_EQ(run.err_lines().size(), 1U) << run.err;
  EXPECT_NE(run.err.find("has no split 'test' (it has: train)"), std::string::npos) << run.err;
}

TEST_F(CliRaster, AResolutionOutOfRangeIsAUsageError) {
  const test::CliResult run =
      run_actseq("raster --data " + dataset() + " --sample 0 --resolution 4 --out " + (dir_ / "x.png").string());
  EXPECT_NE(run.exit_code, 0);
  ASSERT_EQ(run.err_lines().size(), 1U) << run.err;
  EXPECT_NE(run.err.find("--resolution"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace actseq
