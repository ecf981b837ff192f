// UTF-8 validation and the Latin-1 rule; the JSON structure check; the thread splitter.
#include <atomic>
#include <thread>

#include "animkit/core/error.h"

#include "animkit/core/limits.h"
#include "animkit/core/parallel.h"
#include "animkit/core/text.h"
#include "test_support.h"

namespace animkit::test {
namespace {

TEST(Text, Utf8Validation) {
  EXPECT_TRUE(is_valid_utf8("Hips"));
  EXPECT_TRUE(is_valid_utf8("Gel\xc3\xa9nk"));      // é
  EXPECT_TRUE(is_valid_utf8("\xe2\x82\xac"));       // €
  EXPECT_TRUE(is_valid_utf8("\xf0\x9f\x98\x80"));   // U+1F600
  EXPECT_FALSE(is_valid_utf8("Gel\xe9nk"));         // Latin-1 é
  EXPECT_FALSE(is_valid_utf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(is_valid_utf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(is_valid_utf8("\xf4\x90\x80\x80"));  // beyond U+10FFFF
  EXPECT_FALSE(is_valid_utf8("\xe2\x82"));          // cut short
}

TEST(Text, Latin1IsTranscodedOneToOne) {
  bool t = true;
  EXPECT_EQ(utf8_from_legacy("Knie", &t), "Knie");
  EXPECT_FALSE(t);
  EXPECT_EQ(utf8_from_legacy("Gel\xe9nk_\xfc\xdf", &t), "Gel\xc3\xa9nk_\xc3\xbc\xc3\x9f");
  EXPECT_TRUE(t);
  // Every byte value maps to the code point of the same number.
  std::string all;
  for (int c = 1; c < 256; ++c) all += static_cast<char>(c);
  const std::string u = utf8_from_legacy(all);
  EXPECT_TRUE(is_valid_utf8(u));
  EXPECT_EQ(u.size(), 127u + 2u * 128u);
}

TEST(Text, ReportWarnsOncePerFileNamingTheFirstPlace) {
  WarningCapture w;
  {
    LegacyTextReport r("take.bvh");
    EXPECT_EQ(r("Hips", "line 3"), "Hips");
    EXPECT_EQ(r("H\xfc"
                "fte",
                "line 9"),
              "H\xc3\xbc"
              "fte");
    r("Schl\xfcsselbein", "line 20");
  }
  ASSERT_EQ(w.messages().size(), 1u);
  EXPECT_TRUE(contains(w.messages()[0], "take.bvh")) << w.messages()[0];
  EXPECT_TRUE(contains(w.messages()[0], "2 name(s)")) << w.messages()[0];
  EXPECT_TRUE(contains(w.messages()[0], "line 9")) << w.messages()[0];
}

void check(const std::string& text) {
  limits::check_json_structure(reinterpret_cast<const unsigned char*>(text.data()), text.size(), "f.json");
}

TEST(Limits, JsonDepthIsBoundedAndNamesTheByte) {
  check(std::string(limits::kMaxJsonDepth, '[') + std::string(limits::kMaxJsonDepth, ']'));
  const std::string deep = std::string(limits::kMaxJsonDepth + 1, '[');
  expect_input_error([&] { check(deep); }, {"f.json", "byte " + std::to_string(limits::kMaxJsonDepth), "nests deeper"});
  // Brackets inside strings are text, escaped quotes do not end a string.
  check("{\"a\": \"" + std::string(1000, '[') + "\\\"" + std::string(1000, '{') + "\"}");
}

TEST(Limits, JsonValueCountIsBounded) {
  std::string ok = "[";
  for (int i = 0; i < 1000; ++i) ok += "1,\"s\",true,";
  ok += "null]";
  check(ok);
  std::string many = "[";
  many.reserve(2 * limits::kMaxJsonValues + 8);
  for (size_t i = 0; i < limits::kMaxJsonValues; ++i) many += "0,";
  many += "0]";
  expect_input_error([&] { check(many); }, {"more than", "values"});
}

TEST(Parallel, EveryItemOnceAndExceptionsArrive) {
  std::vector<std::atomic<int>> hits(10000);
  parallel_ranges(hits.size(), 4, 100, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) hits[i]++;
  });
  for (auto& h : hits) EXPECT_EQ(h.load(), 1);
  EXPECT_THROW(parallel_ranges(1000, 3, 1,
                               [](size_t b, size_t) {
                                 if (b > 0) throw std::runtime_error("range failed");
                               }),
               std::runtime_error);
  EXPECT_EQ(resolve_thread_count(100000), limits::kMaxThreads);
  EXPECT_GE(resolve_thread_count(0), 1);
}

}  // namespace
}  // namespace animkit::test

namespace animkit {
namespace {

// Warning scopes nest: the inner one receives while it lives, then the outer one again; a
// warning from another thread reaches the scope too.
TEST(Warnings, ScopesNestAndReceiveFromEveryThread) {
  std::vector<std::string> outer, inner;
  {
    const ScopedWarningHandler a([&](const std::string& m) { outer.push_back(m); });
    warn("one");
    {
      const ScopedWarningHandler b([&](const std::string& m) { inner.push_back(m); });
      warn("two");
      std::thread([] { warn("three"); }).join();
    }
    warn("four");
  }
  EXPECT_EQ(outer, (std::vector<std::string>{"one", "four"}));
  EXPECT_EQ(inner, (std::vector<std::string>{"two", "three"}));
}

}  // namespace
}  // namespace animkit
