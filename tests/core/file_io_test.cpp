// Outputs are all-or-nothing: exclusive temporaries, transactions over several files, no
// following of links planted at the target.
#include <sys/stat.h>
#include <unistd.h>

#include "animkit/core/file_io.h"
#include "test_support.h"

namespace animkit::test {
namespace {

void write_text_atomic(const std::string& path, const std::string& text) {
  write_file_atomic(path, [&](std::ostream& out) { out << text; });
}

TEST(FileIo, AtomicWriteReplacesTheTargetAndLeavesNoTemporary) {
  TempDir d;
  write_text(d.file("a.txt"), "old");
  write_text_atomic(d.file("a.txt"), "new contents");
  EXPECT_EQ(read_text(d.file("a.txt")), "new contents");
  EXPECT_EQ(d.list(), std::vector<std::string>{"a.txt"});
}

TEST(FileIo, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  TempDir d;
  write_text(d.file("a.txt"), "old");
  EXPECT_THROW(write_file_atomic(d.file("a.txt"),
                                 [](std::ostream& out) {
                                   out << "half";
                                   throw std::runtime_error("stop");
                                 }),
               std::runtime_error);
  EXPECT_EQ(read_text(d.file("a.txt")), "old");
  EXPECT_EQ(d.list(), std::vector<std::string>{"a.txt"});
}

TEST(FileIo, LargeWritesArriveWhole) {
  TempDir d;
  std::string big(3 << 20, 'x');
  for (size_t i = 0; i < big.size(); i += 4096) big[i] = static_cast<char>('a' + (i / 4096) % 26);
  write_file_atomic(d.file("big.bin"), [&](std::ostream& out) {
    out.write(big.data(), 100);            // buffered
    out.write(big.data() + 100, 1 << 20);  // larger than the buffer: written through
    out << big.substr(100 + (1 << 20));
  });
  EXPECT_EQ(read_text(d.file("big.bin")), big);
}

TEST(FileIo, TransactionCommitsEveryOutputTogether) {
  TempDir d;
  {
    OutputTransaction tx;
    write_text_atomic(d.file("a.txt"), "A");
    write_text_atomic(d.file("b.txt"), "B");
    // Nothing is in place before the commit: only temporaries.
    for (const std::string& name : d.list()) EXPECT_NE(name.find(".tmp-"), std::string::npos) << name;
    tx.commit();
  }
  EXPECT_EQ(d.list(), (std::vector<std::string>{"a.txt", "b.txt"}));
  EXPECT_EQ(read_text(d.file("a.txt")), "A");
}

TEST(FileIo, TransactionWithoutCommitWritesNothing) {
  TempDir d;
  write_text(d.file("b.txt"), "old B");
  {
    OutputTransaction tx;
    write_text_atomic(d.file("a.txt"), "A");
    write_text_atomic(d.file("b.txt"), "B");
    const std::string staged = tx.stage(d.file("c.gif"), ".gif");  // as ffmpeg's output would be
    EXPECT_TRUE(fs::exists(staged));
    EXPECT_EQ(fs::path(staged).extension(), ".gif");
  }  // an error: destroyed without commit
  EXPECT_EQ(d.list(), std::vector<std::string>{"b.txt"});
  EXPECT_EQ(read_text(d.file("b.txt")), "old B");
}

TEST(FileIo, ASymlinkAtTheTargetIsReplacedNotFollowed) {
  TempDir d;
  write_text(d.file("victim.txt"), "precious");
  fs::create_symlink(d.file("victim.txt"), d.file("out.txt"));
  write_text_atomic(d.file("out.txt"), "output");
  EXPECT_EQ(read_text(d.file("victim.txt")), "precious");
  EXPECT_FALSE(fs::is_symlink(d.file("out.txt")));
  EXPECT_EQ(read_text(d.file("out.txt")), "output");
}

TEST(FileIo, TemporariesAreNewFilesEvenWhenNamesAreTaken) {
  TempDir d;
  // Many temporaries for one target: every one is a distinct, new, empty file.
  std::vector<std::string> names;
  for (int i = 0; i < 50; ++i) names.push_back(create_temporary_beside(d.file("out.png"), ".png"));
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::unique(names.begin(), names.end()), names.end());
  for (const std::string& n : names) {
    EXPECT_FALSE(fs::is_symlink(n));
    EXPECT_EQ(fs::file_size(n), 0u);
  }
}

TEST(FileIo, UnwritableDirectoryNamesTheOutput) {
  expect_input_error([] { write_text_atomic("/nonexistent-dir/animkit/out.txt", "x"); },
                     {"/nonexistent-dir/animkit/out.txt", "cannot write"});
}

TEST(FileIo, ReadingRefusesDirectoriesAndSpecialFiles) {
  TempDir d;
  expect_input_error([&] { read_file_bytes(d.path().string()); }, {"is a directory"});
  ASSERT_EQ(mkfifo(d.file("fifo").c_str(), 0600), 0);
  expect_input_error([&] { read_file_bytes(d.file("fifo")); }, {"not a regular file"});
  expect_input_error([&] { read_file_bytes(d.file("missing")); }, {"missing", "cannot open"});
}

}  // namespace
}  // namespace animkit::test
