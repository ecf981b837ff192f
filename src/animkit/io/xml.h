#pragma once
// A small XML reader for the XML-based formats animkit reads (OpenSim .osim models): elements,
// attributes, text, comments, CDATA, the prolog and DOCTYPE skipped; the five named entities
// and numeric character references. No namespaces, no DTD processing. Errors name the file
// and the line. None of the project's dependencies parses XML, hence this.
#include <string>
#include <string_view>
#include <vector>

namespace animkit {

struct XmlNode {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;
  std::string text;  ///< the element's character data, concatenated, entities resolved
  std::vector<XmlNode> children;
  int line = 0;  ///< where the start tag is

  /// First child named `n`, or nullptr.
  const XmlNode* child(std::string_view n) const;
  /// Attribute value, or nullptr.
  const std::string* attribute(std::string_view n) const;
};

/// Parses a whole document; returns its root element. Elements nest at most 256 deep.
XmlNode parse_xml(const char* text, size_t size, const std::string& file);
XmlNode load_xml(const std::string& path);

}  // namespace animkit
