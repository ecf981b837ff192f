#pragma once
// Whole-file reads and crash-safe writes: outputs are written to a temporary file beside the
// target and renamed over it, so an error never leaves a partial file behind.
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace animkit {

/// Reads a whole file; throws InputError naming the file if it cannot be opened or read.
std::vector<unsigned char> read_file_bytes(const std::string& path);

/// Calls `write` with a stream to "<path>.tmp-XXXX" and renames it to `path` when `write`
/// returns and the stream is good; on any error (or exception) the temporary is removed and
/// InputError (or the exception) propagates.
void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Lower-case extension with the dot (".glb"), or "".
std::string file_extension(const std::string& path);

}  // namespace animkit
