#include "actseq/labeler/not_labelable.hpp"

namespace actseq::labeler {

std::string_view to_string(NotLabelableReason reason) {
  switch (reason) {
    case NotLabelableReason::too_few_samples:
      return "too few samples";
    case NotLabelableReason::non_finite_value:
      return "non-finite value";
    case NotLabelableReason::timestamps_not_increasing:
      return "timestamps do not increase";
    case NotLabelableReason::too_short:
      return "too short";
    case NotLabelableReason::off_map:
      return "off the map";
    case NotLabelableReason::unconnected:
      return "unconnected transition";
    case NotLabelableReason::uturn:
      return "u-turn";
    case NotLabelableReason::gap_too_long:
      return "gap too long";
    case NotLabelableReason::wrong_way:
      return "wrong way";
  }
  return "?";
}

}  // namespace actseq::labeler
