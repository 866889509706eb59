// The colour of each driving action, shared by every picture that colours by action (labelled tracks, the replay,
// PR and reliability curves).
#pragma once

#include <optional>

#include "actseq/data/action.hpp"
#include "actseq/render/canvas.hpp"

namespace actseq::render {

// Turns as the lane-graph drawing colours turn lanes (left blue, right vermillion); nullopt (no label, no
// prediction) is grey.
constexpr Colour action_colour(std::optional<data::Action> action) {
  if (!action) return palette::mid_grey;
  switch (*action) {
    case data::Action::cruise:
      return palette::bluish_green;
    case data::Action::turn_left:
      return palette::blue;
    case data::Action::turn_right:
      return palette::vermillion;
    case data::Action::change_left:
      return palette::orange;
    case data::Action::change_right:
      return palette::reddish_purple;
  }
  return palette::black;
}

}  // namespace actseq::render
