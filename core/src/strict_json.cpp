#include "actseq/core/strict_json.hpp"

#include <set>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"

namespace actseq {

nlohmann::json parse_json_strict(std::string_view text, const std::string& source) {
  using Event = nlohmann::json::parse_event_t;
  struct Object {
    std::string name;  // the key this object is the value of ("" at the top)
    std::set<std::string> keys;
  };
  std::vector<Object> open_objects;
  std::string last_key;
  const nlohmann::json::parser_callback_t reject_duplicates = [&](int, Event event, nlohmann::json& parsed) {
    switch (event) {
      case Event::object_start:
        open_objects.push_back({last_key, {}});
        break;
      case Event::object_end:
        if (!open_objects.empty()) open_objects.pop_back();
        break;
      case Event::array_start:
        last_key.clear();  // objects in an array are not the value of the key before it
        break;
      case Event::key: {
        last_key = parsed.get<std::string>();
        if (!open_objects.empty() && !open_objects.back().keys.insert(last_key).second) {
          const std::string& where = open_objects.back().name;
          throw InputError(source, std::nullopt,
                           "duplicate key " + quote_for_message(last_key) +
                               (where.empty() ? std::string(" at the top level") : " in " + quote_for_message(where)) +
                               " (each key may appear once)");
        }
        break;
      }
      default:
        break;
    }
    return true;
  };
  return nlohmann::json::parse(text.begin(), text.end(), reject_duplicates);
}

}  // namespace actseq
