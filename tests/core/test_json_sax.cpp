// The one JSON SAX reader (json_sax.hpp): where each key is, the document as nlohmann builds it, an early stop, and
// the offset of a syntax error; and the strict parser built on it.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/core/json_sax.hpp"
#include "actseq/core/strict_json.hpp"

namespace actseq {
namespace {

struct SeenKey {
  std::string name;
  int depth;
  std::size_t object;
  std::string object_key;
  bool operator==(const SeenKey&) const = default;
};

TEST(JsonSax, EachKeyComesWithItsDepthItsObjectAndTheKeyTheObjectIsUnder) {
  const std::string text = R"({"a": {"b": 1}, "c": [{"d": 2}, {"d": 3}], "e": 4})";
  std::vector<SeenKey> seen;
  const nlohmann::json document = parse_json_watching_keys(text, [&](const JsonKey& key) {
    seen.push_back({std::string(key.name), key.depth, key.object, std::string(key.object_key)});
  });
  EXPECT_EQ(document, nlohmann::json::parse(text));
  const std::vector<SeenKey> expected{{"a", 1, 0, ""}, {"b", 2, 1, "a"}, {"c", 1, 0, ""},
                                      {"d", 3, 2, ""}, {"d", 3, 3, "d"}, {"e", 1, 0, ""}};
  EXPECT_EQ(seen, expected);
}

TEST(JsonSax, ParsingThrowsParseErrorsAndTheWatcherCanStopAScan) {
  EXPECT_THROW(parse_json_watching_keys(R"({"a": })", [](const JsonKey&) {}), nlohmann::json::parse_error);
  // A number beyond double is a parse error like bad syntax (issue #24 class 6), not nlohmann's out_of_range, so
  // every reader names its file.
  EXPECT_THROW(parse_json_watching_keys(R"({"a": 1e999})", [](const JsonKey&) {}), nlohmann::json::parse_error);
  std::vector<std::string> seen;
  scan_json_keys(R"({"a": 1, "stop": 2, "never": 3})", [&](const JsonKey& key) {
    seen.emplace_back(key.name);
    return key.name != "stop";
  });
  EXPECT_EQ(seen, (std::vector<std::string>{"a", "stop"}));
  scan_json_keys("{\"a\": oops", [](const JsonKey&) { return true; });  // bad syntax: no exception
}

TEST(JsonSax, TheErrorOffsetIsTheByteOfTheFirstSyntaxError) {
  EXPECT_EQ(json_error_offset(R"({"a": 1})"), -1);
  EXPECT_EQ(json_error_offset(R"({"a": x})"), 6);
  EXPECT_EQ(json_error_offset("{\"a\": 1,\n \"b\": 1e999}"), 19);  // the end of the number too large for a double
}

TEST(StrictJson, SiblingObjectsInAnArrayMayRepeatEachOthersKeys) {
  const auto j = parse_json_strict(R"({"runs": [{"seed": 1}, {"seed": 2}], "seed": 3, "x": {"seed": 4}})", "r.json");
  EXPECT_EQ(j["runs"][1]["seed"], 2);
  try {
    parse_json_strict(R"({"runs": [{"seed": 1}, {"seed": 2, "seed": 3}]})", "r.json");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_TRUE(std::string(e.what()).starts_with("r.json: duplicate key 'seed'")) << e.what();
  }
}

}  // namespace
}  // namespace actseq
