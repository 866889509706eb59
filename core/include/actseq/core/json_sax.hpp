// The one SAX reader over nlohmann's JSON parser, for readers that need more than json::parse: each object key is
// shown to a watcher that knows where it is (duplicate keys, a format's top-level key), with the document built as
// nlohmann's DOM parser builds it, or not built at all.
#pragma once

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace actseq {

// A key of an object, as the parser reads it. name and object_key point into the parser's buffers: valid only during
// the callback that receives the key (copy what must outlive it).
struct JsonKey {
  std::string_view name;
  int depth = 0;           // objects and arrays open, the key's own object included: 1 = a key of the top level
  std::size_t object = 0;  // which object the key is in: objects are numbered 0, 1, 2... as they open
  // The key read last before the key's object opened, "" when an array opened since: the key whose value the object
  // is (for an object in an array, the last key of the object before it).
  std::string_view object_key;
};

// nlohmann::json::parse(text) (the same document, the same parse_error on bad syntax; a number beyond double is a
// parse_error too, where nlohmann throws out_of_range), with `watch` seeing every key before the document gets it;
// `watch` throws to fail the read.
nlohmann::json parse_json_watching_keys(std::string_view text, const std::function<void(const JsonKey&)>& watch);

// Reads `text` without building a document, showing every key to `watch` until it returns false. Bad syntax ends
// the read without an exception.
void scan_json_keys(std::string_view text, const std::function<bool(const JsonKey&)>& watch);

// Byte offset of the first syntax error in `text` (a number too large for a double included, whose out_of_range
// exception carries no position); -1 when there is none.
std::ptrdiff_t json_error_offset(std::string_view text);

}  // namespace actseq
