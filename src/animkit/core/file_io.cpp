#include "animkit/core/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <new>
#include <streambuf>

#include "animkit/core/error.h"

namespace animkit {

std::vector<unsigned char> read_file_bytes(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);  // a FIFO must not block the open
  if (fd < 0) throw InputError(path, "", std::string("cannot open: ") + std::strerror(errno));
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw InputError(path, "", std::string("cannot read: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw InputError(path, "", "is a directory, not a file");
  if (!S_ISREG(st.st_mode)) throw InputError(path, "", "is not a regular file");
  std::vector<unsigned char> bytes;
  try {
    bytes.resize(static_cast<size_t>(st.st_size));
  } catch (const std::bad_alloc&) {
    throw InputError(path, "", "too large to read into memory (" + std::to_string(st.st_size) + " bytes)");
  }
  size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      throw InputError(path, "byte " + std::to_string(got), std::string("read error: ") + std::strerror(errno));
    if (n == 0) break;  // the file shrank while read: keep what is there
    got += static_cast<size_t>(n);
  }
  bytes.resize(got);
  return bytes;
}

namespace {
// Read once at start-up, before any thread could race on umask().
const mode_t g_umask = [] {
  const mode_t m = ::umask(022);
  ::umask(m);
  return m;
}();
mode_t process_umask() { return g_umask; }
}  // namespace

std::string create_temporary_beside(const std::string& path, const std::string& ext) {
  std::string tmpl = path + ".tmp-XXXXXX" + ext;
  // mkstemps: O_CREAT | O_EXCL, mode 0600; a planted file or symbolic link of that name is
  // never opened, another name is tried instead.
  const int fd = ::mkstemps(tmpl.data(), static_cast<int>(ext.size()));
  if (fd < 0) throw InputError(path, "", std::string("cannot write: ") + std::strerror(errno));
  ::fchmod(fd, 0666 & ~process_umask());  // as an ordinary new file gets
  ::close(fd);
  return tmpl;
}

namespace {

thread_local OutputTransaction* t_current = nullptr;

void rename_into_place(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    throw InputError(path, "", std::string("cannot rename the temporary output into place: ") + std::strerror(e));
  }
}

// A minimal buffered stream over a file descriptor that is already open (the exclusive temp).
class FdBuf : public std::streambuf {
 public:
  explicit FdBuf(int fd) : fd_(fd) { setp(buf_, buf_ + sizeof buf_); }
  ~FdBuf() override { sync(); }
  bool failed() const { return failed_; }

 protected:
  int_type overflow(int_type c) override {
    if (sync() != 0) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n >= static_cast<std::streamsize>(sizeof buf_)) {
      if (sync() != 0 || !write_all(s, static_cast<size_t>(n))) return 0;
      return n;
    }
    return std::streambuf::xsputn(s, n);
  }
  int sync() override {
    const size_t n = static_cast<size_t>(pptr() - pbase());
    if (n && !write_all(pbase(), n)) return -1;
    setp(buf_, buf_ + sizeof buf_);
    return 0;
  }

 private:
  bool write_all(const char* p, size_t n) {
    while (n > 0 && !failed_) {
      const ssize_t w = ::write(fd_, p, n);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) {
        failed_ = true;
        break;
      }
      p += w, n -= static_cast<size_t>(w);
    }
    return !failed_;
  }
  int fd_;
  bool failed_ = false;
  char buf_[1 << 16];
};

}  // namespace

OutputTransaction::OutputTransaction() : previous_(t_current) { t_current = this; }

OutputTransaction::~OutputTransaction() {
  if (!committed_)
    for (const Staged& s : staged_) std::remove(s.tmp.c_str());
  t_current = previous_;
}

OutputTransaction* OutputTransaction::current() { return t_current; }

std::string OutputTransaction::stage(const std::string& path, const std::string& ext) {
  std::string tmp = create_temporary_beside(path, ext);
  staged_.push_back({tmp, path});
  return tmp;
}

void OutputTransaction::adopt(const std::string& tmp, const std::string& path) { staged_.push_back({tmp, path}); }

void OutputTransaction::commit() {
  for (size_t i = 0; i < staged_.size(); ++i) {
    try {
      rename_into_place(staged_[i].tmp, staged_[i].path);
    } catch (...) {
      for (size_t k = i + 1; k < staged_.size(); ++k) std::remove(staged_[k].tmp.c_str());
      committed_ = true;
      throw;
    }
  }
  committed_ = true;
}

void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = create_temporary_beside(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    std::remove(tmp.c_str());
    throw InputError(path, "", std::string("cannot write: ") + std::strerror(errno));
  }
  bool ok = false;
  try {
    FdBuf buf(fd);
    std::ostream out(&buf);
    write(out);
    out.flush();
    ok = out.good() && !buf.failed();
  } catch (...) {
    ::close(fd);
    std::remove(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) ok = false;
  if (!ok) {
    std::remove(tmp.c_str());
    throw InputError(path, "", "write error (disk full?)");
  }
  if (OutputTransaction* tx = OutputTransaction::current()) return tx->adopt(tmp, path);
  rename_into_place(tmp, path);
}

std::string file_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace animkit
