#include "animkit/core/text.h"

#include "animkit/core/error.h"

namespace animkit {

bool is_valid_utf8(std::string_view s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const auto* end = p + s.size();
  while (p < end) {
    const unsigned c = *p;
    if (c < 0x80) {
      ++p;
      continue;
    }
    int n;
    unsigned cp;
    if ((c & 0xE0) == 0xC0)
      n = 1, cp = c & 0x1F;
    else if ((c & 0xF0) == 0xE0)
      n = 2, cp = c & 0x0F;
    else if ((c & 0xF8) == 0xF0)
      n = 3, cp = c & 0x07;
    else
      return false;
    if (end - p <= n) return false;
    for (int k = 1; k <= n; ++k) {
      if ((p[k] & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (p[k] & 0x3F);
    }
    static constexpr unsigned kMin[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    p += n + 1;
  }
  return true;
}

std::string utf8_from_legacy(std::string_view s, bool* transcoded) {
  if (transcoded) *transcoded = false;
  if (is_valid_utf8(s)) return std::string(s);
  if (transcoded) *transcoded = true;
  std::string out;
  out.reserve(s.size() * 2);
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x80) {
      out += ch;
    } else {
      out += static_cast<char>(0xC0 | (c >> 6));
      out += static_cast<char>(0x80 | (c & 0x3F));
    }
  }
  return out;
}

std::string user_message(std::string_view t, size_t max) {
  while (!t.empty() && t.front() == '[') {
    const size_t close = t.find("] ");
    if (close == std::string_view::npos || t.substr(0, close).find(' ') != std::string_view::npos) break;
    t.remove_prefix(close + 2);
  }
  std::string out;
  for (const char c : t) {
    if (out.size() >= max) {
      // Cut on a character boundary, never inside a UTF-8 sequence.
      while (!out.empty() && (static_cast<unsigned char>(out.back()) & 0xC0) == 0x80) out.pop_back();
      if (!out.empty() && static_cast<unsigned char>(out.back()) >= 0xC0) out.pop_back();
      return out + "...";
    }
    out += (c == '\n' || c == '\r') ? ';' : c;
  }
  while (!out.empty() && (out.back() == ';' || out.back() == ' ')) out.pop_back();
  return utf8_from_legacy(out);
}

std::string name_list(const std::vector<std::string>& names, size_t max) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < max; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > max) out += ", and " + std::to_string(names.size() - max) + " more";
  return out;
}

LegacyTextReport::~LegacyTextReport() {
  if (count_ == 0) return;
  try {
    warn(file_ + ": " + std::to_string(count_) +
         " name(s) are not UTF-8 and were read as Latin-1 (first: " + first_where_ + ")");
  } catch (...) {
  }
}

std::string LegacyTextReport::operator()(std::string_view s, const std::string& where) {
  bool t = false;
  std::string out = utf8_from_legacy(s, &t);
  if (t && count_++ == 0) first_where_ = where;
  return out;
}

}  // namespace animkit
