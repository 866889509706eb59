// Private helpers shared by the map readers: line numbers from byte offsets and strict XML attribute access.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <pugixml.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/core/parse.hpp"
#include "actseq/map/readers.hpp"

namespace actseq::map::detail {

// Maps a byte offset in a text to its 1-based line number.
class LineIndex {
 public:
  explicit LineIndex(std::string_view text) {
    newlines_.reserve(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')));
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') newlines_.push_back(i);
  }
  long line_of(std::ptrdiff_t offset) const {
    if (offset < 0) return 1;
    const auto before = std::lower_bound(newlines_.begin(), newlines_.end(), static_cast<std::size_t>(offset));
    return static_cast<long>(before - newlines_.begin()) + 1;
  }

 private:
  std::vector<std::size_t> newlines_;
};

// A parsed XML document that knows its source name and line numbers, so every error can say "file:line: ...".
class XmlDocument {
 public:
  XmlDocument(std::string_view text, std::string source) : source_(std::move(source)), lines_(text) {
    check(document_.load_buffer(text.data(), text.size(), pugi::parse_default, pugi::encoding_utf8));
  }
  // Same, parsing the text where it lies instead of copying it (pugixml's in-place mode; the document keeps it).
  XmlDocument(std::string&& text, std::string source)
      : source_(std::move(source)), lines_(text), text_(std::move(text)) {
    check(document_.load_buffer_inplace(text_.data(), text_.size(), pugi::parse_default, pugi::encoding_utf8));
  }
  XmlDocument(const XmlDocument&) = delete;  // nodes point into text_
  XmlDocument& operator=(const XmlDocument&) = delete;

  pugi::xml_node root() const { return document_.document_element(); }
  const std::string& source() const { return source_; }
  long line_of(const pugi::xml_node& node) const { return lines_.line_of(node.offset_debug()); }

  // Throws unless the root element is `expected` (what_for says which format wanted it).
  void require_root(const char* expected, const char* what_for) const {
    if (std::string_view(root().name()) != expected)
      throw InputError(
          source_, line_of(root()),
          std::string("root element <") + root().name() + "> is not <" + expected + "> (" + what_for + ")");
  }

  [[noreturn]] void fail(const pugi::xml_node& node, const std::string& what) const {
    throw InputError(source_, line_of(node), what);
  }

  // The attribute's text; throws naming the element and `context` (e.g. "lane :J0_0_0") when it is missing.
  std::string_view required(const pugi::xml_node& node, const char* attribute, const std::string& context) const {
    const pugi::xml_attribute a = node.attribute(attribute);
    if (!a) fail(node, context + ": <" + node.name() + "> has no attribute '" + attribute + "'");
    return a.value();
  }
  std::optional<std::string_view> optional(const pugi::xml_node& node, const char* attribute) const {
    const pugi::xml_attribute a = node.attribute(attribute);
    if (!a) return std::nullopt;
    return std::string_view(a.value());
  }

  double finite_double(const pugi::xml_node& node, const char* attribute, const std::string& context) const {
    const std::string_view text = required(node, attribute, context);
    const auto value = parse_finite_double(text);
    if (!value) fail(node, context + ": " + attribute + "=\"" + std::string(text) + "\" is not a finite number");
    return *value;
  }
  std::int64_t integer(const pugi::xml_node& node, const char* attribute, const std::string& context) const {
    const std::string_view text = required(node, attribute, context);
    const auto value = parse_int(text);
    if (!value) fail(node, context + ": " + attribute + "=\"" + std::string(text) + "\" is not an integer");
    return *value;
  }

 private:
  void check(const pugi::xml_parse_result& result) const {
    if (!result)
      throw InputError(source_, lines_.line_of(result.offset), std::string("invalid XML: ") + result.description());
  }

  std::string source_;
  LineIndex lines_;
  std::string text_;  // the parsed text when parsed in place (declared before document_, which points into it)
  pugi::xml_document document_;
};

// Refuses a map file from its first 64 KiB, before the whole file is read (a 2 GB NUL file took 22-36 s and 2 GB):
// a NUL byte (XML and JSON text have none), 64 KiB of white space, or a first character that starts neither XML nor
// JSON. Says nothing when the file cannot be opened or is no regular file: read_file then reports or reads it.
void check_map_head(const std::filesystem::path& path);

// parse_sumo_net on a text the reader may take over (read_map and read_sumo_net hand it their file): parsed in place,
// and freed with the XML tree before the lane graph is built.
LaneGraph parse_sumo_net_text(std::string text, const std::string& source, const MapReadOptions& options);

}  // namespace actseq::map::detail
