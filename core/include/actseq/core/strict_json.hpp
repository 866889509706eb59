// Strict JSON reading for files that promise it (scenarios, labeler configs): a key named twice in one object is
// an error, not "the last one wins".
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace actseq {

// nlohmann::json::parse(text), which throws nlohmann::json::parse_error on bad syntax as before; a duplicate key in
// any object is an InputError naming `source`, the key and the object it is in.
nlohmann::json parse_json_strict(std::string_view text, const std::string& source);

}  // namespace actseq
