#include "actseq/data/action.hpp"

namespace actseq::data {

std::string_view to_code(Action action) {
  switch (action) {
    case Action::cruise:
      return "c";
    case Action::turn_left:
      return "tl";
    case Action::turn_right:
      return "tr";
    case Action::change_left:
      return "ll";
    case Action::change_right:
      return "lr";
  }
  return "c";
}

std::optional<Action> parse_action(std::string_view code) {
  for (Action a : all_actions)
    if (to_code(a) == code) return a;
  return std::nullopt;
}

std::vector<Action> ordered_sequence(const std::vector<Action>& per_step) {
  std::vector<Action> out;
  for (Action a : per_step)
    if (out.empty() || out.back() != a) out.push_back(a);
  return out;
}

std::string format_sequence(const std::vector<Action>& sequence) {
  std::string out;
  for (Action a : sequence) {
    if (!out.empty()) out += ',';
    out += to_code(a);
  }
  return out;
}

}  // namespace actseq::data
