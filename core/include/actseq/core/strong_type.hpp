// Tagged strong index type (after OSRM's Alias): a LaneIndex cannot be passed as a track index.
#pragma once

#include <compare>
#include <cstdint>
#include <functional>
#include <ostream>

namespace actseq {

template <typename Tag, typename Rep = std::uint32_t>
class StrongIndex {
 public:
  using rep_type = Rep;
  constexpr StrongIndex() = default;
  constexpr explicit StrongIndex(Rep value) : value_(value) {}
  constexpr Rep value() const { return value_; }
  // NOLINTNEXTLINE(modernize-use-nullptr): clang-tidy flags the 0 of the defaulted <=>, a false positive
  constexpr auto operator<=>(const StrongIndex&) const = default;
  friend std::ostream& operator<<(std::ostream& os, StrongIndex i) { return os << i.value_; }

 private:
  Rep value_{0};
};

}  // namespace actseq

template <typename Tag, typename Rep>
struct std::hash<actseq::StrongIndex<Tag, Rep>> {
  std::size_t operator()(actseq::StrongIndex<Tag, Rep> i) const noexcept { return std::hash<Rep>{}(i.value()); }
};
