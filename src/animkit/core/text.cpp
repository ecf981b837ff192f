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
    if ((c & 0xE0) == 0xC0) n = 1, cp = c & 0x1F;
    else if ((c & 0xF0) == 0xE0) n = 2, cp = c & 0x0F;
    else if ((c & 0xF8) == 0xF0) n = 3, cp = c & 0x07;
    else return false;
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

LegacyTextReport::~LegacyTextReport() {
  if (count_ == 0) return;
  try {
    warn(file_ + ": " + std::to_string(count_) + " name(s) are not UTF-8 and were read as Latin-1 (first: " + first_where_ + ")");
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
