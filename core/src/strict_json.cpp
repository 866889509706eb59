#include "actseq/core/strict_json.hpp"

#include <set>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/core/json_sax.hpp"
#include "actseq/core/message.hpp"

namespace actseq {

nlohmann::json parse_json_strict(std::string_view text, const std::string& source) {
  struct Object {
    std::size_t number;  // JsonKey::object
    int depth;           // JsonKey::depth of its keys
    std::string name;    // the key this object is the value of ("" at the top)
    std::set<std::string, std::less<>> keys;
  };
  std::vector<Object> objects;  // the objects around this key that have keys, innermost last
  return parse_json_watching_keys(text, [&](const JsonKey& key) {
    // Deeper objects, and another object at this key's depth, have closed.
    while (!objects.empty() && (objects.back().depth > key.depth ||
                                (objects.back().depth == key.depth && objects.back().number != key.object)))
      objects.pop_back();
    if (objects.empty() || objects.back().number != key.object)
      objects.push_back({key.object, key.depth, std::string(key.object_key), {}});
    if (!objects.back().keys.emplace(key.name).second) {
      const std::string& where = objects.back().name;
      throw InputError(source, std::nullopt,
                       "duplicate key " + quote_for_message(key.name) +
                           (where.empty() ? std::string(" at the top level") : " in " + quote_for_message(where)) +
                           " (each key may appear once)");
    }
  });
}

}  // namespace actseq
