#pragma once
// Whole-file reads and all-or-nothing writes: every output is written to an exclusively created
// temporary file beside its target and renamed over it only when complete, so an error never
// leaves a partial file behind; an OutputTransaction extends that to every output of a command.
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace animkit {

/// Reads a whole file; throws InputError naming the file if it cannot be opened or read.
std::vector<unsigned char> read_file_bytes(const std::string& path);

/// Creates a new, empty temporary file beside `path` ("<path>.tmp-XXXXXX<ext>", with O_EXCL:
/// never an existing file, never through a symbolic link) and returns its name; `ext` keeps a
/// tool that picks its format from the name happy. Throws InputError naming `path`.
std::string create_temporary_beside(const std::string& path, const std::string& ext = "");

/// All outputs of one command, or none. While a transaction is alive on this thread,
/// write_file_atomic (and every writer built on it, and stage()) leaves each output in its
/// temporary file; commit() renames them all into place once every one is complete. A
/// transaction destroyed without commit() (an error, an exception) removes the temporaries.
class OutputTransaction {
 public:
  OutputTransaction();
  ~OutputTransaction();
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;

  /// An exclusive temporary for `path` that becomes `path` on commit (for outputs that another
  /// program writes, such as ffmpeg's videos).
  std::string stage(const std::string& path, const std::string& ext = "");
  /// Hands over a complete temporary file `tmp` that becomes `path` on commit.
  void adopt(const std::string& tmp, const std::string& path);
  /// Renames every staged output into place (in the order staged).
  void commit();

  /// The innermost live transaction of this thread, or nullptr.
  static OutputTransaction* current();

 private:
  struct Staged {
    std::string tmp, path;
  };
  std::vector<Staged> staged_;
  OutputTransaction* previous_;
  bool committed_ = false;
};

/// Calls `write` with a stream to an exclusive temporary beside `path` and, once `write` returns
/// and the stream is good, renames it to `path` (or, inside an OutputTransaction, hands it to
/// the transaction). On any error (or exception) the temporary is removed and InputError (or the
/// exception) propagates.
void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Lower-case extension with the dot (".glb"), or "".
std::string file_extension(const std::string& path);

}  // namespace animkit
