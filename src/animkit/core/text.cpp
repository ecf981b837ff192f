#include "animkit/core/text.h"

#include <algorithm>
#include <cctype>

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

namespace {
std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}
// Levenshtein distance, two rows.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

std::vector<std::string> closest_names(std::string_view query, const std::vector<std::string>& names, size_t max) {
  const std::string q = lower(query.substr(0, 200));
  std::vector<std::pair<size_t, size_t>> scored;  // (score, index)
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty()) continue;
    const std::string n = lower(std::string_view(names[i]).substr(0, 200));
    const bool related = !q.empty() && (n.find(q) != std::string::npos || q.find(n) != std::string::npos);
    // Containing the query beats any distance; among those, the shorter (closer) name first.
    scored.emplace_back(related ? n.size() : 1000 + edit_distance(q, n), i);
  }
  std::stable_sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (const auto& [score, i] : scored) {
    if (out.size() >= max) break;
    if (std::find(out.begin(), out.end(), names[i]) == out.end()) out.push_back(names[i]);
  }
  return out;
}

std::string unknown_name_message(const std::string& what, const std::string& query,
                                 const std::vector<std::string>& names) {
  std::string msg = "no " + what + " named \"" + query.substr(0, 200) + "\"";
  const std::vector<std::string> near = closest_names(query, names, names.size() <= 8 ? 8 : 5);
  if (near.empty()) return msg + " (the file has none with a name)";
  msg += names.size() <= 8 ? " (the file has: " : " (closest: ";
  for (size_t i = 0; i < near.size(); ++i) msg += (i ? ", \"" : "\"") + near[i] + "\"";
  return msg + ")";
}

std::string quoted_token(std::string_view t, size_t max) {
  const size_t n = std::min(t.size(), max);
  std::string s;
  s.reserve(n + 5);
  s.push_back('"');
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(t[i]);
    s.push_back(c < 0x20 || c == 0x7f ? '?' : static_cast<char>(c));
  }
  if (t.size() > max) s += "...";
  s.push_back('"');
  return s;
}

}  // namespace animkit
