#include "actseq/core/message.hpp"

#include <fmt/format.h>

namespace actseq {

namespace {

// Length of the valid UTF-8 sequence starting at text[i] (1..4), or 0 if the bytes there are not valid UTF-8.
std::size_t utf8_sequence_length(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  std::size_t length = 0;
  char32_t code = 0;
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2;
    code = lead & 0x1F;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3;
    code = lead & 0x0F;
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4;
    code = lead & 0x07;
  } else {
    return 0;
  }
  if (i + length > text.size()) return 0;
  for (std::size_t k = 1; k < length; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    code = (code << 6) | (byte(i + k) & 0x3F);
  }
  const bool overlong = (length == 3 && code < 0x800) || (length == 4 && code < 0x10000);
  const bool surrogate = code >= 0xD800 && code <= 0xDFFF;
  if (overlong || surrogate || code > 0x10FFFF) return 0;
  return length;
}

bool is_c1_control(std::string_view sequence) {  // U+0080..U+009F: CSI and friends on some terminals
  return sequence.size() == 2 && static_cast<unsigned char>(sequence[0]) == 0xC2 &&
         static_cast<unsigned char>(sequence[1]) < 0xA0;
}

// Appends the escaped form of the character at text[i]; returns how many input bytes it took.
std::size_t append_escaped(std::string& out, std::string_view text, std::size_t i) {
  const auto c = static_cast<unsigned char>(text[i]);
  if (c >= 0x20 && c < 0x7F) {
    out.push_back(static_cast<char>(c));
    return 1;
  }
  switch (c) {
    case '\n':
      out += "\\n";
      return 1;
    case '\r':
      out += "\\r";
      return 1;
    case '\t':
      out += "\\t";
      return 1;
    default:
      break;
  }
  if (c >= 0x80) {
    const std::size_t length = utf8_sequence_length(text, i);
    if (length > 0 && !is_c1_control(text.substr(i, length))) {
      out.append(text.substr(i, length));
      return length;
    }
  }
  out += fmt::format("\\x{:02x}", c);
  return 1;
}

}  // namespace

std::string quote_for_message(std::string_view value, std::size_t max_chars) {
  std::string out = "'";
  std::size_t i = 0;
  for (std::size_t chars = 0; i < value.size() && chars < max_chars; ++chars) i += append_escaped(out, value, i);
  out.push_back('\'');
  if (i < value.size()) out += fmt::format("...({} bytes)", value.size());
  return out;
}

std::string one_line(std::string_view message, std::size_t max_bytes) {
  std::string out;
  std::size_t i = 0;
  while (i < message.size() && out.size() < max_bytes) i += append_escaped(out, message, i);
  if (i < message.size()) out += fmt::format("... (message cut, {} bytes)", message.size());
  return out;
}

}  // namespace actseq
