#include "actseq/data/sample.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "actseq/core/error.hpp"
#include "binary_io.hpp"

namespace actseq::data {

namespace {

// Stored codes are fixed here, independent of the enums' declaration order.
std::uint8_t object_type_code(ObjectType type) {
  switch (type) {
    case ObjectType::agent:
      return 0;
    case ObjectType::av:
      return 1;
    case ObjectType::others:
      return 2;
  }
  return 2;
}

ObjectType object_type_from_code(std::uint8_t code, const std::string& source) {
  switch (code) {
    case 0:
      return ObjectType::agent;
    case 1:
      return ObjectType::av;
    case 2:
      return ObjectType::others;
    default:
      throw InputError(source, std::nullopt, fmt::format("unknown object type code {}", code));
  }
}

Action action_from_code(std::uint8_t code, const std::string& source) {
  if (code >= action_count) throw InputError(source, std::nullopt, fmt::format("unknown action code {}", code));
  return all_actions[code];
}

void write_actions(binary::Writer& w, const std::vector<Action>& actions) {
  w.u16(static_cast<std::uint16_t>(actions.size()));
  for (Action a : actions) w.u8(static_cast<std::uint8_t>(a));
}

std::vector<Action> read_actions(binary::Reader& r, const char* field) {
  std::vector<Action> actions(r.u16(field));
  for (Action& a : actions) a = action_from_code(r.u8(field), r.source());
  return actions;
}

bool finite(const AgentState& s) {
  return std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.vx_mps) && std::isfinite(s.vy_mps);
}

bool plain_file_name(const std::string& key) {
  return !key.empty() && key != "." && key != ".." && key.front() != '.' &&
         key.find_first_of("/\\") == std::string::npos;
}

}  // namespace

std::string sample_id(const Sample& sample) {
  return fmt::format("{}/{}@{:.3f}", sample.scene, sample.target_id, sample.t0_s);
}

std::vector<std::string> sample_problems(const Sample& s, std::size_t observed_steps, std::size_t future_steps) {
  std::vector<std::string> problems;
  if (s.scene.empty()) problems.push_back("empty scene name");
  if (s.target_id.empty()) problems.push_back("empty target id");
  if (!plain_file_name(s.map_key)) problems.push_back(fmt::format("map key '{}' is not a plain file name", s.map_key));
  if (!std::isfinite(s.t0_s)) problems.push_back("t0 is not finite");
  if (!std::isfinite(s.origin_x_m) || !std::isfinite(s.origin_y_m)) problems.push_back("origin is not finite");

  std::set<std::string> ids;
  for (const AgentHistory& agent : s.agents) {
    if (agent.id.empty()) problems.push_back("agent with an empty id");
    if (!ids.insert(agent.id).second) problems.push_back(fmt::format("agent '{}' appears twice", agent.id));
    if (agent.observed.size() != observed_steps) {
      problems.push_back(fmt::format("agent '{}' has {} observed steps, expected {}", agent.id, agent.observed.size(),
                                     observed_steps));
      continue;
    }
    std::size_t present = 0;
    for (std::size_t k = 0; k < agent.observed.size(); ++k) {
      if (!agent.observed[k]) continue;
      ++present;
      if (!finite(*agent.observed[k]))
        problems.push_back(fmt::format("agent '{}' has a non-finite state at observed step {}", agent.id, k));
    }
    if (present == 0) problems.push_back(fmt::format("agent '{}' is present at no observed step", agent.id));
  }
  if (s.target >= s.agents.size()) {
    problems.push_back(fmt::format("target index {} out of range ({} agents)", s.target, s.agents.size()));
  } else {
    const AgentHistory& target = s.agents[s.target];
    if (target.id != s.target_id)
      problems.push_back(fmt::format("target agent id '{}' differs from target id '{}'", target.id, s.target_id));
    for (std::size_t k = 0; k < target.observed.size(); ++k)
      if (!target.observed[k]) problems.push_back(fmt::format("target absent at observed step {}", k));
  }

  if (s.future_labels.size() != future_steps)
    problems.push_back(fmt::format("{} future labels, expected {}", s.future_labels.size(), future_steps));
  if (s.truth_labels && s.truth_labels->size() != future_steps)
    problems.push_back(fmt::format("{} truth labels, expected {}", s.truth_labels->size(), future_steps));
  if (s.future_positions.size() != future_steps)
    problems.push_back(fmt::format("{} future positions, expected {}", s.future_positions.size(), future_steps));
  for (std::size_t k = 0; k < s.future_positions.size(); ++k)
    if (!std::isfinite(s.future_positions[k].x_m) || !std::isfinite(s.future_positions[k].y_m))
      problems.push_back(fmt::format("non-finite future position at future step {}", k));
  return problems;
}

void validate_sample(const Sample& sample, std::size_t observed_steps, std::size_t future_steps) {
  const std::vector<std::string> problems = sample_problems(sample, observed_steps, future_steps);
  if (problems.size() == 1) throw InputError("sample " + sample_id(sample) + ": " + problems.front());
  if (!problems.empty()) throw InputError("sample " + sample_id(sample) + ": " + join_problems(problems));
}

WeightClass weight_class(const std::vector<Action>& future_labels) {
  WeightClass result = WeightClass::plain;
  for (Action a : future_labels) {
    if (is_lane_change(a)) return WeightClass::lane_change;
    if (a == Action::turn_left || a == Action::turn_right) result = WeightClass::turn;
  }
  return result;
}

std::string_view to_string(WeightClass weight_class) {
  switch (weight_class) {
    case WeightClass::plain:
      return "plain";
    case WeightClass::turn:
      return "turn";
    case WeightClass::lane_change:
      return "lane_change";
  }
  return "plain";
}

void SamplingWeights::validate() const {
  for (double w : {plain, turn, lane_change})
    if (!std::isfinite(w) || w <= 0) throw ConfigError(fmt::format("sampling weight {} must be finite and > 0", w));
}

double SamplingWeights::of(WeightClass weight_class) const {
  switch (weight_class) {
    case WeightClass::plain:
      return plain;
    case WeightClass::turn:
      return turn;
    case WeightClass::lane_change:
      return lane_change;
  }
  return plain;
}

std::string encode_sample(const Sample& s) {
  std::string out;
  binary::Writer w(out);
  w.str(s.scene);
  w.str(s.target_id);
  w.f64(s.t0_s);
  w.str(s.map_key);
  w.f64(s.origin_x_m);
  w.f64(s.origin_y_m);
  w.u32(s.target);
  w.u32(static_cast<std::uint32_t>(s.agents.size()));
  for (const AgentHistory& agent : s.agents) {
    w.str(agent.id);
    w.u8(object_type_code(agent.type));
    w.u16(static_cast<std::uint16_t>(agent.observed.size()));
    for (const std::optional<AgentState>& state : agent.observed) {
      w.u8(state ? 1 : 0);
      if (!state) continue;
      w.f32(state->x_m);
      w.f32(state->y_m);
      w.f32(state->vx_mps);
      w.f32(state->vy_mps);
    }
  }
  write_actions(w, s.future_labels);
  w.u8(s.truth_labels ? 1 : 0);
  if (s.truth_labels) write_actions(w, *s.truth_labels);
  w.u16(static_cast<std::uint16_t>(s.future_positions.size()));
  for (const RelativePosition& p : s.future_positions) {
    w.f32(p.x_m);
    w.f32(p.y_m);
  }
  return out;
}

Sample decode_sample(std::string_view bytes, const std::string& source) {
  binary::Reader r(bytes, source);
  Sample s;
  s.scene = r.str("scene");
  s.target_id = r.str("target id");
  s.t0_s = r.f64("t0");
  s.map_key = r.str("map key");
  s.origin_x_m = r.f64("origin");
  s.origin_y_m = r.f64("origin");
  s.target = r.u32("target index");
  const std::uint32_t agent_count = r.u32("agent count");
  // Each agent takes at least 7 bytes: a corrupt count must not allocate gigabytes.
  if (agent_count > r.remaining() / 7)
    throw InputError(source, std::nullopt, fmt::format("agent count {} exceeds the record", agent_count));
  s.agents.resize(agent_count);
  for (AgentHistory& agent : s.agents) {
    agent.id = r.str("agent id");
    agent.type = object_type_from_code(r.u8("object type"), source);
    agent.observed.resize(r.u16("observed steps"));
    for (std::optional<AgentState>& state : agent.observed) {
      const std::uint8_t present = r.u8("present flag");
      if (present > 1) throw InputError(source, std::nullopt, fmt::format("bad present flag {}", present));
      if (present == 0) continue;
      AgentState st;
      st.x_m = r.f32("state");
      st.y_m = r.f32("state");
      st.vx_mps = r.f32("state");
      st.vy_mps = r.f32("state");
      state = st;
    }
  }
  s.future_labels = read_actions(r, "future labels");
  const std::uint8_t has_truth = r.u8("truth flag");
  if (has_truth > 1) throw InputError(source, std::nullopt, fmt::format("bad truth flag {}", has_truth));
  if (has_truth) s.truth_labels = read_actions(r, "truth labels");
  s.future_positions.resize(r.u16("future positions"));
  for (RelativePosition& p : s.future_positions) {
    p.x_m = r.f32("future position");
    p.y_m = r.f32("future position");
  }
  if (r.remaining() != 0)
    throw InputError(source, std::nullopt, fmt::format("{} unexpected bytes after the sample", r.remaining()));
  return s;
}

}  // namespace actseq::data
