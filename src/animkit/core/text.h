#pragma once
// Text that reaches a user or an output file is UTF-8. Names in older files (BVH joints, C3D
// labels, OpenSim markers written by European tools) are often Latin-1: they are transcoded
// byte by byte (Latin-1 maps one-to-one onto U+0000..U+00FF), and the reader warns once.
#include <string>
#include <string_view>
#include <vector>

namespace animkit {

/// True when `s` is well-formed UTF-8 (no overlong forms, no surrogates, at most U+10FFFF).
bool is_valid_utf8(std::string_view s);

/// `s` itself when it is valid UTF-8; otherwise `s` read as Latin-1 (ISO 8859-1) and written
/// as UTF-8, with *transcoded set to true.
std::string utf8_from_legacy(std::string_view s, bool* transcoded = nullptr);

/// A library's message made fit for a user: a leading "[json.exception.parse_error.101] " (or
/// any "[lib.tag] " prefix) removed, newlines folded, and cut to `max` bytes with "...".
std::string user_message(std::string_view library_text, size_t max = 300);

/// A file's token for a message: in double quotes, cut to `max` bytes with "..." (a crafted
/// file may hold a megabyte-long one), control characters (a damaged file's NUL bytes) as '?'.
std::string quoted_token(std::string_view token, size_t max = 80);

/// "a, b, c" for at most `max` names, then ", and N more".
std::string name_list(const std::vector<std::string>& names, size_t max = 10);

/// The names most like `query`, best first, for an "unknown name" message: those containing it
/// or contained in it (case-insensitively), then by edit distance; at most `max`.
std::vector<std::string> closest_names(std::string_view query, const std::vector<std::string>& names, size_t max = 5);

/// "no joint named \"Hand\" (closest: \"LeftHand\", \"RightHand\")" — `what` is "joint", "node"...;
/// every name listed when there are few.
std::string unknown_name_message(const std::string& what, const std::string& query,
                                 const std::vector<std::string>& names);

/// The lines of a text one at a time, numbered from 1, as views into it: "\n", "\r\n" and a
/// lone "\r" (old Mac exports) each end one; a UTF-8 byte order mark is skipped.
class TextLines {
 public:
  TextLines(const char* text, size_t size) : p_(text), end_(text + size) {
    if (size >= 3 && static_cast<unsigned char>(text[0]) == 0xEF && static_cast<unsigned char>(text[1]) == 0xBB &&
        static_cast<unsigned char>(text[2]) == 0xBF)
      p_ += 3;
  }
  bool next(std::string_view* line) {
    if (p_ >= end_) return false;
    const char* b = p_;
    while (p_ < end_ && *p_ != '\n' && *p_ != '\r') ++p_;
    *line = std::string_view(b, static_cast<size_t>(p_ - b));
    if (p_ < end_) p_ += (*p_ == '\r' && p_ + 1 < end_ && p_[1] == '\n') ? 2 : 1;
    ++number_;
    return true;
  }
  int number() const { return number_; }  ///< of the line next() gave last
  size_t remaining() const { return static_cast<size_t>(end_ - p_); }  ///< bytes not read yet

 private:
  const char* p_;
  const char* end_;
  int number_ = 0;
};

/// Collects the transcodings of one file's names and warns once, naming the file and the first
/// place (e.g. "line 12"), when the reader is done.
class LegacyTextReport {
 public:
  explicit LegacyTextReport(std::string file) : file_(std::move(file)) {}
  ~LegacyTextReport();
  /// `s` as UTF-8; `where` names the place of the first transcoded name in the warning.
  std::string operator()(std::string_view s, const std::string& where);

 private:
  std::string file_, first_where_;
  size_t count_ = 0;
};

}  // namespace animkit
