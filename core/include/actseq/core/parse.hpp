// Strict number parsing for readers: the whole field must be a finite number.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace actseq {

// nullopt unless `text` (surrounding spaces allowed) is entirely a finite double.
std::optional<double> parse_finite_double(std::string_view text);
// nullopt unless `text` is entirely a base-10 integer.
std::optional<std::int64_t> parse_int(std::string_view text);
std::string_view trim(std::string_view text);

}  // namespace actseq
