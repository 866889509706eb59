// The five driving actions of the paper and ordered sequences of them, shared by labeler, sim, eval, predictor.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace actseq::data {

// Fixed class order (also the tie-break order of ordered-sequence decoding and the network's output order).
enum class Action : unsigned char { cruise = 0, turn_left = 1, turn_right = 2, change_left = 3, change_right = 4 };
inline constexpr std::size_t action_count = 5;
constexpr bool is_lane_change(Action a) { return a == Action::change_left || a == Action::change_right; }
inline constexpr std::array<Action, action_count> all_actions = {Action::cruise, Action::turn_left, Action::turn_right,
                                                                 Action::change_left, Action::change_right};

// Short codes: c, tl, tr, ll, lr.
std::string_view to_code(Action action);
std::optional<Action> parse_action(std::string_view code);

// Run-length collapse of a per-step sequence: (c,c,ll,ll,c) -> (c,ll,c).
std::vector<Action> ordered_sequence(const std::vector<Action>& per_step);
// "c,ll,c"
std::string format_sequence(const std::vector<Action>& sequence);

}  // namespace actseq::data
