// One dataset sample: a 5 s window of one target vehicle as parametric data (states, labels, map reference),
// from which the predictor draws rasters on the fly; plus its canonical binary encoding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/track.hpp"

namespace actseq::data {

// Smoothed state at one observed step. float32 keeps a sample small; positions are relative to
// Sample::origin (so they stay precise in float), velocities are in the global (city / network) frame.
struct AgentState {
  float x_m = 0;
  float y_m = 0;
  float vx_mps = 0;
  float vy_mps = 0;
  bool operator==(const AgentState&) const = default;
};

// One agent's observed history: one entry per observed step, nullopt where the agent is not present.
struct AgentHistory {
  std::string id;  // source track id
  ObjectType type = ObjectType::others;
  std::vector<std::optional<AgentState>> observed;
  bool operator==(const AgentHistory&) const = default;
};

struct RelativePosition {
  float x_m = 0;
  float y_m = 0;
  bool operator==(const RelativePosition&) const = default;
};

struct Sample {
  std::string scene;      // source scene: Argoverse file name, SUMO run id
  std::string target_id;  // track id of the target (== agents[target].id)
  double t0_s = 0;        // time of the last observed step
  std::string map_key;    // file name of the map under <dataset>/maps/
  double origin_x_m = 0;  // target's smoothed position at t0 in the map frame: all positions are relative to it
  double origin_y_m = 0;
  std::uint32_t target = 0;                         // index into agents
  std::vector<AgentHistory> agents;                 // target and others, states smoothed over the observed steps only
  std::vector<Action> future_labels;                // the target's automatic labels, one per future step
  std::optional<std::vector<Action>> truth_labels;  // simulator ground truth (SUMO datasets), one per future step
  std::vector<RelativePosition> future_positions;   // the target's raw positions on the future grid

  const AgentHistory& target_agent() const { return agents.at(target); }
  // Run-length collapse of future_labels: (c,c,ll,ll,c) -> (c,ll,c).
  std::vector<Action> ordered_future() const { return ordered_sequence(future_labels); }
  bool operator==(const Sample&) const = default;
};

// "scene/target@t0" with t0 to the millisecond, for messages.
std::string sample_id(const Sample& sample);

// Every problem of a sample (wrong step counts, target absent at an observed step, non-finite numbers,
// duplicate agent ids, a map key that is not a plain file name...); empty when it is fine.
std::vector<std::string> sample_problems(const Sample& sample, std::size_t observed_steps, std::size_t future_steps);
// Throws InputError("sample <id>: N problems: ...") unless sample_problems is empty.
void validate_sample(const Sample& sample, std::size_t observed_steps, std::size_t future_steps);

// The paper's weighted random sampling (sec. "Training"): the class of a sample from its future labels.
// A lane change in the horizon wins over a turn (it carries the larger weight).
enum class WeightClass : std::uint8_t { plain = 0, turn = 1, lane_change = 2 };
WeightClass weight_class(const std::vector<Action>& future_labels);
std::string_view to_string(WeightClass weight_class);

struct SamplingWeights {
  double plain = 1.0;
  double turn = 3.0;          // the paper: x3 if a turn is in the horizon
  double lane_change = 10.0;  // the paper: x10 if a lane change is
  void validate() const;      // throws ConfigError unless all are finite and > 0
  double of(WeightClass weight_class) const;
};

// Canonical little-endian encoding (format of shard records, also the input of the dataset's content hash):
// equal samples give equal bytes, and decode(encode(s)) == s.
std::string encode_sample(const Sample& sample);
// Throws InputError(`source`, "...") on truncated or malformed bytes.
Sample decode_sample(std::string_view bytes, const std::string& source);

}  // namespace actseq::data
