#include "actseq/core/json_sax.hpp"

#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace actseq {

namespace {

using nlohmann::json;

// nlohmann's SAX interface: forwards to its DOM builder when there is a document to build, keeps track of where
// each key is, and asks the watcher about it first.
class KeyWatchingSax {
 public:
  using number_integer_t = json::number_integer_t;
  using number_unsigned_t = json::number_unsigned_t;
  using number_float_t = json::number_float_t;
  using string_t = json::string_t;
  using binary_t = json::binary_t;

  // `document` nullptr: nothing is built, and a syntax error stops the read (its position kept) instead of throwing.
  KeyWatchingSax(json* document, const std::function<bool(const JsonKey&)>& watch) : watch_(watch) {
    if (document != nullptr) dom_.emplace(*document, true);
  }

  bool null() { return !dom_ || dom_->null(); }
  bool boolean(bool v) { return !dom_ || dom_->boolean(v); }
  bool number_integer(number_integer_t v) { return !dom_ || dom_->number_integer(v); }
  bool number_unsigned(number_unsigned_t v) { return !dom_ || dom_->number_unsigned(v); }
  bool number_float(number_float_t v, const string_t& s) { return !dom_ || dom_->number_float(v, s); }
  bool string(string_t& v) { return !dom_ || dom_->string(v); }
  bool binary(binary_t& v) { return !dom_ || dom_->binary(v); }
  bool start_object(std::size_t n) {
    ++depth_;
    if (open_objects_ == objects_.size()) objects_.emplace_back();
    OpenObject& opened = objects_[open_objects_++];  // slots are reused: their strings keep their capacity
    opened.number = objects_opened_++;
    opened.key = last_key_;
    return !dom_ || dom_->start_object(n);
  }
  bool key(string_t& k) {
    last_key_ = k;
    const OpenObject& in = objects_[open_objects_ - 1];  // a key is always inside an object
    if (!watch_(JsonKey{k, depth_, in.number, in.key})) return false;
    return !dom_ || dom_->key(k);
  }
  bool end_object() {
    --depth_;
    --open_objects_;
    return !dom_ || dom_->end_object();
  }
  bool start_array(std::size_t n) {
    ++depth_;
    last_key_.clear();  // objects in an array are not the value of the key before it
    return !dom_ || dom_->start_array(n);
  }
  bool end_array() {
    --depth_;
    return !dom_ || dom_->end_array();
  }
  template <class Exception>
  bool parse_error(std::size_t position, const std::string& token, const Exception& ex) {
    if constexpr (std::is_same_v<Exception, json::out_of_range>) {
      // A number beyond double (1e999) is a malformed file like any syntax error, so that every reader's
      // parse_error handler names the file (#24 class 6); nlohmann reports it as out_of_range.
      const std::string what = ex.what();
      const auto syntax = json::parse_error::create(406, position, what.substr(what.find("] ") + 2), nullptr);
      if (dom_) return dom_->parse_error(position, token, syntax);  // throws
      error_position_ = position;
      return false;
    }
    if (dom_) return dom_->parse_error(position, token, ex);  // throws
    error_position_ = position;
    return false;
  }

  // nlohmann's position of the first syntax error (bytes read, counting the bad one); 0 when there was none.
  std::size_t error_position() const { return error_position_; }

 private:
  struct OpenObject {
    std::size_t number = 0;
    std::string key;
  };

  const std::function<bool(const JsonKey&)>& watch_;
  std::optional<nlohmann::detail::json_sax_dom_parser<json>> dom_;
  int depth_ = 0;
  std::vector<OpenObject> objects_;  // the first open_objects_ are open, innermost last
  std::size_t open_objects_ = 0;
  std::size_t objects_opened_ = 0;
  std::string last_key_;
  std::size_t error_position_ = 0;
};

std::size_t scan(std::string_view text, const std::function<bool(const JsonKey&)>& watch) {
  KeyWatchingSax sax(nullptr, watch);
  json::sax_parse(text.begin(), text.end(), &sax);
  return sax.error_position();
}

}  // namespace

json parse_json_watching_keys(std::string_view text, const std::function<void(const JsonKey&)>& watch) {
  const std::function<bool(const JsonKey&)> watch_all = [&](const JsonKey& key) {
    watch(key);
    return true;
  };
  json document;
  KeyWatchingSax sax(&document, watch_all);
  json::sax_parse(text.begin(), text.end(), &sax);
  return document;
}

void scan_json_keys(std::string_view text, const std::function<bool(const JsonKey&)>& watch) { scan(text, watch); }

std::ptrdiff_t json_error_offset(std::string_view text) {
  return static_cast<std::ptrdiff_t>(scan(text, [](const JsonKey&) { return true; })) - 1;
}

}  // namespace actseq
