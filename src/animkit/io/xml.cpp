#include "animkit/io/xml.h"

#include <cstring>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/limits.h"
#include "animkit/core/text.h"

namespace animkit {

const XmlNode* XmlNode::child(std::string_view n) const {
  for (const XmlNode& c : children)
    if (c.name == n) return &c;
  return nullptr;
}

const std::string* XmlNode::attribute(std::string_view n) const {
  for (const auto& a : attributes)
    if (a.first == n) return &a.second;
  return nullptr;
}

namespace {

constexpr int kMaxDepth = limits::kMaxXmlDepth;

class XmlParser {
 public:
  XmlParser(const char* t, size_t n, const std::string& file) : p_(t), end_(t + n), file_(file) {}

  XmlNode document() {
    skip_misc();
    if (p_ >= end_ || *p_ != '<') fail("no root element");
    XmlNode root = element(0);
    skip_misc();
    if (p_ < end_) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file_, "line " + std::to_string(line_), what);
  }

  bool starts(const char* s) const {
    const size_t n = std::strlen(s);
    return static_cast<size_t>(end_ - p_) >= n && std::memcmp(p_, s, n) == 0;
  }
  void advance(size_t n = 1) {
    for (size_t k = 0; k < n && p_ < end_; ++k, ++p_)
      if (*p_ == '\n') ++line_;
  }
  // Skips to just past `terminator`; an error naming `what` if the file ends first.
  void skip_past(const char* terminator, const char* what) {
    while (p_ < end_ && !starts(terminator)) advance();
    if (p_ >= end_) fail(std::string("unterminated ") + what);
    advance(std::strlen(terminator));
  }
  static bool space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  void skip_space() {
    while (p_ < end_ && space(*p_)) advance();
  }
  // Whitespace, comments, processing instructions and DOCTYPE between markup.
  void skip_misc() {
    for (;;) {
      skip_space();
      if (starts("<!--"))
        skip_past("-->", "comment");
      else if (starts("<?"))
        skip_past("?>", "processing instruction");
      else if (starts("<!DOCTYPE"))
        skip_past(">", "DOCTYPE");
      else
        return;
    }
  }
  static bool name_char(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.' || c == ':' || static_cast<unsigned char>(c) >= 0x80;
  }
  std::string name() {
    const char* b = p_;
    while (p_ < end_ && name_char(*p_)) ++p_;
    if (p_ == b)
      fail(p_ < end_ ? std::string("expected a name, found '") + *p_ + "'"
                     : "expected a name, found the end of the file");
    return std::string(b, p_);
  }
  // Appends the character data up to `stop`, resolving references.
  void char_data(std::string& out, char stop) {
    while (p_ < end_ && *p_ != stop) {
      if (*p_ == '&') {
        out += reference();
      } else {
        if (stop == '"' || stop == '\'') {
          if (*p_ == '<') fail("'<' in an attribute value");
        }
        out += *p_;
        advance();
      }
    }
  }
  std::string reference() {
    advance();  // '&'
    const char* b = p_;
    while (p_ < end_ && *p_ != ';' && p_ - b < 12) ++p_;
    if (p_ >= end_ || *p_ != ';') fail("unterminated character reference");
    const std::string_view r(b, static_cast<size_t>(p_ - b));
    ++p_;
    if (r == "lt") return "<";
    if (r == "gt") return ">";
    if (r == "amp") return "&";
    if (r == "quot") return "\"";
    if (r == "apos") return "'";
    if (r.size() >= 2 && r[0] == '#') {
      unsigned long code = 0;
      const bool hex = r[1] == 'x';
      for (size_t k = hex ? 2 : 1; k < r.size(); ++k) {
        const char c = r[k];
        const int d = c >= '0' && c <= '9'          ? c - '0'
                      : hex && c >= 'a' && c <= 'f' ? c - 'a' + 10
                      : hex && c >= 'A' && c <= 'F' ? c - 'A' + 10
                                                    : -1;
        if (d < 0) fail("bad character reference &" + std::string(r) + ";");
        code = code * (hex ? 16 : 10) + static_cast<unsigned long>(d);
        if (code > 0x10FFFF) fail("character reference &" + std::string(r) + "; is beyond Unicode");
      }
      if ((hex && r.size() == 2) || code == 0) fail("bad character reference &" + std::string(r) + ";");
      return utf8(code);
    }
    fail("unknown entity &" + std::string(r) + ";");
  }
  static std::string utf8(unsigned long c) {
    std::string s;
    if (c < 0x80)
      s += static_cast<char>(c);
    else if (c < 0x800)
      s += static_cast<char>(0xC0 | (c >> 6)), s += static_cast<char>(0x80 | (c & 0x3F));
    else if (c < 0x10000)
      s += static_cast<char>(0xE0 | (c >> 12)), s += static_cast<char>(0x80 | ((c >> 6) & 0x3F)),
          s += static_cast<char>(0x80 | (c & 0x3F));
    else
      s += static_cast<char>(0xF0 | (c >> 18)), s += static_cast<char>(0x80 | ((c >> 12) & 0x3F)),
          s += static_cast<char>(0x80 | ((c >> 6) & 0x3F)), s += static_cast<char>(0x80 | (c & 0x3F));
    return s;
  }

  XmlNode element(int depth) {
    if (depth >= kMaxDepth) fail("elements nest deeper than " + std::to_string(kMaxDepth));
    XmlNode node;
    node.line = line_;
    advance();  // '<'
    node.name = name();
    for (;;) {
      skip_space();
      if (p_ >= end_) fail("unterminated start tag <" + node.name + ">");
      if (*p_ == '/') {
        advance();
        if (p_ >= end_ || *p_ != '>') fail("expected '>' after '/' in <" + node.name + ">");
        advance();
        return node;
      }
      if (*p_ == '>') {
        advance();
        break;
      }
      std::string key = name();
      skip_space();
      if (p_ >= end_ || *p_ != '=') fail("attribute " + key + " of <" + node.name + "> has no value");
      advance();
      skip_space();
      if (p_ >= end_ || (*p_ != '"' && *p_ != '\''))
        fail("attribute " + key + " of <" + node.name + ">: the value must be quoted");
      const char q = *p_;
      advance();
      std::string value;
      char_data(value, q);
      if (p_ >= end_) fail("unterminated value of attribute " + key);
      advance();
      if (node.attribute(key)) fail("attribute " + key + " repeated in <" + node.name + ">");
      node.attributes.emplace_back(std::move(key), std::move(value));
    }
    // Content.
    for (;;) {
      if (p_ >= end_) fail("<" + node.name + "> (line " + std::to_string(node.line) + ") is not closed");
      if (*p_ != '<') {
        char_data(node.text, '<');
        continue;
      }
      if (starts("</")) {
        advance(2);
        const std::string closing = name();
        if (closing != node.name)
          fail("</" + closing + "> closes <" + node.name + "> (line " + std::to_string(node.line) + ")");
        skip_space();
        if (p_ >= end_ || *p_ != '>') fail("expected '>' in </" + closing + ">");
        advance();
        return node;
      }
      if (starts("<!--")) {
        skip_past("-->", "comment");
      } else if (starts("<![CDATA[")) {
        advance(9);
        const char* b = p_;
        skip_past("]]>", "CDATA section");
        node.text.append(b, static_cast<size_t>(p_ - 3 - b));
      } else if (starts("<?")) {
        skip_past("?>", "processing instruction");
      } else {
        node.children.push_back(element(depth + 1));
      }
    }
  }

  const char* p_;
  const char* end_;
  const std::string& file_;
  int line_ = 1;
};

}  // namespace

XmlNode parse_xml(const char* text, size_t size, const std::string& file) {
  XmlNode doc = XmlParser(text, size, file).document();
  // XML says UTF-8 unless declared otherwise; files from older tools are Latin-1 without saying
  // so. Every name, attribute and text is valid UTF-8 from here on.
  LegacyTextReport legacy(file);
  std::vector<XmlNode*> stack{&doc};
  while (!stack.empty()) {
    XmlNode& n = *stack.back();
    stack.pop_back();
    const std::string where = "line " + std::to_string(n.line);
    n.name = legacy(n.name, where);
    n.text = legacy(n.text, where);
    for (auto& [k, v] : n.attributes) k = legacy(k, where), v = legacy(v, where);
    for (XmlNode& c : n.children) stack.push_back(&c);
  }
  return doc;
}

XmlNode load_xml(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  return parse_xml(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path);
}

}  // namespace animkit
