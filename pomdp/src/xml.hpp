// A small, private XML reader for the POMDPX importer: enough XML 1.0 to read SARSOP's files
// (declaration, comments, CDATA, DOCTYPE skipped, attributes in either quote style, the five
// predefined entities and numeric character references), tracking `line:col` for every element,
// attribute and text run so the importer can point at the exact place of a semantic error.
//
// Not a validating parser and not namespace-aware: `xsi:foo` is just an attribute name. Malformed
// input (unterminated tags, mismatched end tags, text after the root) throws mforge::InputError;
// callers convert it to an Error at their public entry point.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace mforge::pomdp::xml {

struct Position {
  int line = 0;
  int col = 0;
};

struct Attribute {
  std::string name;
  std::string value;
  Position where;  // of the attribute name
};

struct Element {
  std::string name;
  std::vector<Attribute> attributes;
  std::vector<Element> children;
  // Character data directly inside this element (children's text excluded), entities decoded.
  std::string text;
  Position where;       // of the '<' that opens the element
  Position text_where;  // of the first character of `text` (the char after the start tag when empty)

  const Attribute* attribute(std::string_view attr_name) const;
  // First child with that name, or nullptr.
  const Element* child(std::string_view child_name) const;
};

// Parses a whole document and returns its root element. Throws InputError on malformed XML.
Element parse(std::string_view text, const std::string& filename);

}  // namespace mforge::pomdp::xml
