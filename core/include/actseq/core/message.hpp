// Safe echoing of user values into one-line error messages: bounded length, no terminal control bytes.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace actseq {

// `value` in single quotes for an error message: at most `max_chars` characters of it (then "...(N bytes)"),
// control bytes (ESC, BEL, CR, newline...), C1 controls and invalid UTF-8 written as \n, \t, \xHH; valid UTF-8 kept.
std::string quote_for_message(std::string_view value, std::size_t max_chars = 80);

// A whole message made fit for one terminal line: control bytes and invalid UTF-8 escaped as in quote_for_message
// (no quotes added), cut after `max_bytes` bytes of output with "... (message cut, N bytes)".
std::string one_line(std::string_view message, std::size_t max_bytes = 4000);

}  // namespace actseq
