// The batch loader: batches come out in order, identical for any worker count (augmentation included), hold the
// labels of the chosen source, and a bad sample's error reaches the consumer at its batch.
#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/predictor/batch_loader.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "raster_test_data.hpp"

namespace actseq::predictor {
namespace {

using data::Action;

// Ten targets along the corridor at 10 m intervals, driving east at 8..17 m/s, each with a neighbour; sample i's
// labels are cruise except a lane change left from step i on, and its truth labels (all but sample 7's) are all
// cruise.
std::vector<data::Sample> corridor_samples() {
  std::vector<data::Sample> samples;
  for (int i = 0; i < 10; ++i) {
    data::Sample s =
        test::target_only_sample("scene-" + std::to_string(i), 8.0F + static_cast<float>(i), 0.0F, 40.0 + 10 * i, 0.5);
    s.agents.push_back(test::other_agent("neighbour", 6.0F, 3.5F, 9.0F, 0.0F, static_cast<std::size_t>(i)));
    for (std::size_t k = static_cast<std::size_t>(i); k < 30; ++k) s.future_labels[k] = Action::change_left;
    if (i != 7) s.truth_labels = std::vector<Action>(30, Action::cruise);
    samples.push_back(std::move(s));
  }
  return samples;
}

class BatchLoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    test::write_corridor_dataset(dir_.path(), corridor_samples());
    reader_.emplace(dir_.path());
    maps_.emplace(*reader_);
  }

  std::vector<Batch> all_batches(std::vector<std::size_t> order, LoaderOptions options, RasterSpec spec) {
    BatchLoader loader(*reader_, "train", spec, std::move(order), options, *maps_);
    std::vector<Batch> batches;
    while (std::optional<Batch> batch = loader.next()) batches.push_back(std::move(*batch));
    EXPECT_FALSE(loader.next().has_value());  // stays finished
    EXPECT_GE(loader.wait_seconds(), 0.0);
    return batches;
  }

  test::ScratchDir dir_{"batch_loader"};
  std::optional<data::DatasetReader> reader_;
  std::optional<MapCache> maps_;
};

TEST_F(BatchLoaderTest, BatchesAreInOrderAndIdenticalForOneAndThreeWorkers) {
  const std::vector<std::size_t> order = {3, 1, 4, 1, 5, 9, 2, 6, 5, 3, 5};  // repeats allowed; 11 = 3 + 3 + 3 + 2
  RasterSpec spec;
  spec.resolution_px = 32;
  LoaderOptions options;
  options.batch_size = 3;
  options.augment = true;
  options.seed = 11;
  options.queue_batches = 2;
  const std::vector<Batch> one = all_batches(order, options, spec);
  options.workers = 3;
  const std::vector<Batch> three = all_batches(order, options, spec);

  ASSERT_EQ(one.size(), 4U);
  ASSERT_EQ(three.size(), 4U);
  const Rasterizer rasterizer(spec);
  std::vector<float> expected(spec.floats_per_sample());
  for (std::size_t b = 0; b < one.size(); ++b) {
    const std::size_t size = b < 3 ? 3 : 2;
    EXPECT_EQ(one[b].size, size);
    EXPECT_EQ(one[b].samples, std::vector<std::size_t>(order.begin() + static_cast<std::ptrdiff_t>(3 * b),
                                                       order.begin() + static_cast<std::ptrdiff_t>(3 * b + size)));
    EXPECT_EQ(one[b].inputs.size(), size * spec.floats_per_sample());
    EXPECT_EQ(one[b].samples, three[b].samples);
    EXPECT_EQ(one[b].labels, three[b].labels);
    EXPECT_EQ(one[b].inputs, three[b].inputs) << "batch " << b;
    for (std::size_t j = 0; j < size; ++j) {
      const std::size_t k = 3 * b + j;  // position in the order
      const data::Sample sample = reader_->get("train", order[k]);
      // Labels: sample i changes lanes from step i on (value 3 = change_left).
      for (std::size_t step = 0; step < label_steps; ++step)
        EXPECT_EQ(one[b].labels[j * label_steps + step], step >= order[k] ? 3 : 0);
      // Inputs: the sample drawn with the rotation of its position in the order.
      const double rotation = augmentation_rotation_rad(11, k, 5.0);
      EXPECT_LE(std::abs(rotation), 5.0 * std::numbers::pi / 180);
      rasterizer.render(sample, maps_->get("corridor.xml").get(), rotation, expected);
      EXPECT_TRUE(std::equal(expected.begin(), expected.end(),
                             one[b].inputs.begin() + static_cast<std::ptrdiff_t>(j * spec.floats_per_sample())))
          << "batch " << b << " sample " << j;
    }
  }
  // The two copies of sample 1 (positions 1 and 3 of the order) are turned differently.
  EXPECT_NE(augmentation_rotation_rad(11, 1, 5.0), augmentation_rotation_rad(11, 3, 5.0));
}

TEST_F(BatchLoaderTest, TruthLabelsAreUsedWhenAsked) {
  LoaderOptions options;
  options.batch_size = 2;
  options.labels = LabelSource::truth;
  const std::vector<Batch> batches = all_batches({0, 9}, options, RasterSpec{.resolution_px = 16});
  ASSERT_EQ(batches.size(), 1U);
  EXPECT_EQ(batches[0].labels, std::vector<std::int64_t>(2 * label_steps, 0));  // all cruise, not sample 0's ll
}

TEST_F(BatchLoaderTest, ABadSamplesErrorIsRethrownAtItsBatchAndAfter) {
  LoaderOptions options;
  options.batch_size = 2;
  options.workers = 2;
  options.labels = LabelSource::truth;  // sample 7 has none
  BatchLoader loader(*reader_, "train", RasterSpec{.resolution_px = 16}, {0, 1, 2, 3, 7, 4, 5, 6}, options, *maps_);
  EXPECT_TRUE(loader.next().has_value());
  EXPECT_TRUE(loader.next().has_value());
  for (int attempt = 0; attempt < 2; ++attempt) {
    try {
      loader.next();
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("scene-7/target@10.000 has no truth labels"), std::string::npos) << e.what();
    }
  }
}

TEST_F(BatchLoaderTest, PositionsBeyondTheSplitAndBadOptionsAreConfigErrors) {
  try {
    BatchLoader loader(*reader_, "train", RasterSpec{}, {0, 10}, LoaderOptions{}, *maps_);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("split 'train' has 10 samples (0..9)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(BatchLoader(*reader_, "nope", RasterSpec{}, {0}, LoaderOptions{}, *maps_), ConfigError);
  LoaderOptions zero_batch;
  zero_batch.batch_size = 0;
  EXPECT_THROW(BatchLoader(*reader_, "train", RasterSpec{}, {0}, zero_batch, *maps_), ConfigError);
}

TEST_F(BatchLoaderTest, ReadingThroughOpenShardsGivesTheSamplesOfPlainReads) {
  data::ShardStreams shards;  // what each worker keeps
  for (const std::size_t i : {3, 0, 9, 3, 5}) EXPECT_EQ(reader_->get("train", i, shards), reader_->get("train", i));
  EXPECT_THROW(reader_->get("train", 10, shards), ConfigError);
  EXPECT_EQ(reader_->get("train", 4, shards), reader_->get("train", 4));  // still usable after an error
}

TEST_F(BatchLoaderTest, RecycledBatchesComeBackFilledAfresh) {
  LoaderOptions options;
  options.batch_size = 3;
  const RasterSpec spec{.resolution_px = 16};
  const std::vector<std::size_t> order = {0, 1, 2, 3, 4, 5, 6};
  const std::vector<Batch> fresh = all_batches(order, options, spec);
  BatchLoader loader(*reader_, "train", spec, order, options, *maps_);
  for (std::size_t b = 0; b < fresh.size(); ++b) {
    std::optional<Batch> batch = loader.next();
    ASSERT_TRUE(batch.has_value());
    EXPECT_EQ(batch->inputs, fresh[b].inputs) << "batch " << b;
    EXPECT_EQ(batch->labels, fresh[b].labels) << "batch " << b;
    EXPECT_EQ(batch->samples, fresh[b].samples) << "batch " << b;
    std::fill(batch->inputs.begin(), batch->inputs.end(), 9.0F);  // garbage the next fill must overwrite
    loader.recycle(std::move(*batch));
  }
  EXPECT_FALSE(loader.next().has_value());
}

TEST_F(BatchLoaderTest, AnEmptyOrderGivesNoBatches) {
  EXPECT_TRUE(all_batches({}, LoaderOptions{}, RasterSpec{.resolution_px = 16}).empty());
}

TEST_F(BatchLoaderTest, StoppingEarlyJoinsTheWorkers) {
  LoaderOptions options;
  options.batch_size = 1;
  options.workers = 3;
  std::vector<std::size_t> order(40, 2);
  BatchLoader loader(*reader_, "train", RasterSpec{.resolution_px = 16}, order, options, *maps_);
  EXPECT_TRUE(loader.next().has_value());
  // The destructor stops the workers, which wait for queue room: the test finishing is the assertion.
}

// The training and inference loader draws a dataset's recorded signal states (here: every corridor lane red from
// step 1, so all 5 frames show +1 on the lanes), and zeros (with a note for the command) for a dataset without.
TEST_F(BatchLoaderTest, TheTrafficLightLayerShowsTheDatasetsSignalStates) {
  RasterSpec spec{.resolution_px = 32};
  spec.lane_layers.traffic_lights = true;
  const std::size_t pixels = spec.pixels_per_layer();
  const auto lit_traffic_pixels = [&](const Batch& batch, std::size_t frame) {
    std::vector<float> values;
    const float* layer = batch.inputs.data() + layer_offset(spec, frame, RasterChannel::traffic_light);
    for (std::size_t p = 0; p < pixels; ++p)
      if (layer[p] != 0) values.push_back(layer[p]);
    return values;
  };
  LoaderOptions options;
  options.batch_size = 1;
  const std::vector<Batch> unknown = all_batches({0}, options, spec);
  for (std::size_t frame = 0; frame < raster_frame_count; ++frame)
    EXPECT_TRUE(lit_traffic_pixels(unknown[0], frame).empty());
  EXPECT_NE(missing_signals_note(*reader_, spec).find("records no traffic-light states"), std::string::npos);
  EXPECT_EQ(missing_signals_note(*reader_, RasterSpec{}), "");  // a spec without the layer needs none

  test::ScratchDir signalled{"batch_loader_signals"};
  {
    data::DatasetBuildOptions build;
    build.unit_count = 1;
    data::DatasetWriter writer(signalled.path(), build);
    writer.add_map("corridor.xml", map::format_argoverse1_xml(test::three_lane_corridor()));
    data::SignalRecord all_red;
    for (const map::Lane& lane : maps_->get("corridor.xml")->lanes())
      all_red.changes.push_back({1, lane.external_id, 'r'});
    std::sort(all_red.changes.begin(), all_red.changes.end(),
              [](const data::SignalChange& a, const data::SignalChange& b) { return a.lane_id < b.lane_id; });
    writer.add_signals("corridor.xml", data::format_signal_record(all_red));
    writer.write_unit(data::BuildUnit(0), "train", corridor_samples());
    writer.finalize();
  }
  const data::DatasetReader reader(signalled.path());
  MapCache maps(reader);
  EXPECT_EQ(missing_signals_note(reader, spec), "");
  BatchLoader loader(reader, "train", spec, {0}, options, maps);
  const std::optional<Batch> batch = loader.next();
  ASSERT_TRUE(batch);
  const std::vector<float> frame0 = lit_traffic_pixels(*batch, 0);
  EXPECT_GT(frame0.size(), 20U);
  for (const float value : frame0) EXPECT_EQ(value, 1.0F);
  for (std::size_t frame = 1; frame < raster_frame_count; ++frame)
    EXPECT_EQ(lit_traffic_pixels(*batch, frame), frame0) << frame;
}

}  // namespace
}  // namespace actseq::predictor
