#include "animkit/render/video.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/render/renderer.h"

extern char** environ;

namespace animkit::render {

namespace {

std::string ffmpeg_executable() {
  const char* env = std::getenv("ANIMKIT_FFMPEG");
  if (env && *env) return env;
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t end = dirs.find(':', start);
    const std::string dir = dirs.substr(start, end == std::string::npos ? std::string::npos : end - start);
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/ffmpeg";
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

std::string last_lines(const std::string& file, size_t max_chars = 600) {
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  if (text.size() > max_chars) text = "..." + text.substr(text.size() - max_chars);
  for (char& c : text)
    if (c == '\n') c = ' ';
  return text;
}

}  // namespace

VideoFormat video_format_for(const std::string& path) {
  const std::string ext = file_extension(path);
  if (ext == ".gif") return VideoFormat::Gif;
  if (ext == ".mp4") return VideoFormat::Mp4;
  throw InputError(path, "--out", "unknown extension \"" + ext + "\": animations are written as .gif or .mp4");
}

std::string ffmpeg_problem() {
  if (const char* env = std::getenv("ANIMKIT_FFMPEG"); env && *env && access(env, X_OK) != 0)
    return std::string("ANIMKIT_FFMPEG=") + env + " is not an executable";
  if (ffmpeg_executable().empty())
    return "the ffmpeg command-line tool is not on PATH (Debian: apt-get install ffmpeg; scripts/setup-deps.sh "
           "installs it)";
  return {};
}

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : path_(path), width_(width), height_(height) {
  const VideoFormat format = video_format_for(path);
  validate_image_size(width, height);
  if (!(fps > 0) || !std::isfinite(fps) || fps > 1000)
    throw InputError(path, "--fps", "must be between 0 and 1000 frames per second");
  if (const std::string why = ffmpeg_problem(); !why.empty())
    throw EnvironmentError(path, "cannot write video: " + why);
  // Created now (exclusively, never through a link): an unwritable directory is reported
  // before any frame is rendered.
  tmp_ = create_temporary_beside(path, format == VideoFormat::Gif ? ".gif" : ".mp4");
  log_ = create_temporary_beside(path, ".log");
  char size[32], rate[32];
  std::snprintf(size, sizeof size, "%dx%d", width, height);
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  std::vector<std::string> args = {
      ffmpeg_executable(), "-hide_banner", "-loglevel", "error", "-nostdin",   "-y", "-f", "rawvideo",
      "-pix_fmt",          "rgb24",        "-s",        size,    "-framerate", rate, "-i", "pipe:0"};
  if (format == VideoFormat::Gif) {
    // One palette from every frame (the background gradient needs its greys), error diffusion
    // limited to changed areas so the still background does not shimmer.
    args.insert(args.end(), {"-filter_complex",
                             "[0:v]split[a][b];[a]palettegen=max_colors=256:stats_mode=full[p];"
                             "[b][p]paletteuse=dither=sierra2_4a:diff_mode=rectangle",
                             "-loop", "0", "-fflags", "+bitexact", "-f", "gif", tmp_});
  } else {
    args.insert(args.end(), {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf",
                             "18", "-preset", "medium", "-movflags", "+faststart", "-f", "mp4", tmp_});
  }
  int fds[2];
  if (pipe(fds) != 0) {
    std::remove(tmp_.c_str());
    throw EnvironmentError(path, std::string("cannot start ffmpeg: ") + std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], 0);
  posix_spawn_file_actions_addclose(&actions, fds[1]);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, log_.c_str(), O_WRONLY | O_NOFOLLOW, 0);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  if (rc != 0) {
    ::close(fds[1]);
    std::remove(tmp_.c_str());
    std::remove(log_.c_str());
    throw EnvironmentError(path, std::string("cannot start ffmpeg: ") + std::strerror(rc));
  }
  pid_ = pid;
  pipe_fd_ = fds[1];
  fcntl(pipe_fd_, F_SETFD, FD_CLOEXEC);
}

VideoWriter::~VideoWriter() {
  if (!finished_) abort();
}

void VideoWriter::abort() {
  if (pipe_fd_ >= 0) ::close(pipe_fd_), pipe_fd_ = -1;
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  if (!tmp_.empty()) std::remove(tmp_.c_str());
  if (!log_.empty()) std::remove(log_.c_str());
  finished_ = true;
}

void VideoWriter::add_frame(const Image& frame) {
  if (finished_ || pipe_fd_ < 0) throw InputError(path_, "", "the video is already finished");
  if (frame.width != width_ || frame.height != height_)
    throw InputError(path_, "frame " + std::to_string(frames_), "frame size differs from the video's");
  // A dying ffmpeg must give EPIPE here, not kill the process with SIGPIPE.
  struct sigaction ignore {
  }, old{};
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ignore, &old);
  const uint8_t* p = frame.rgb.data();
  size_t left = frame.rgb.size();
  int error = 0;
  while (left > 0) {
    const ssize_t n = ::write(pipe_fd_, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = errno;
      break;
    }
    p += n, left -= static_cast<size_t>(n);
  }
  sigaction(SIGPIPE, &old, nullptr);
  if (left > 0) {
    const std::string msg = last_lines(log_);
    abort();
    throw EnvironmentError(path_, "ffmpeg stopped reading frames (" + std::string(std::strerror(error)) + ")" +
                                      (msg.empty() ? "" : ": " + msg));
  }
  ++frames_;
}

void VideoWriter::finish() {
  if (finished_) return;
  ::close(pipe_fd_);
  pipe_fd_ = -1;
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string msg = last_lines(log_);
    abort();
    throw EnvironmentError(path_, "ffmpeg failed" + (msg.empty() ? std::string() : ": " + msg));
  }
  std::remove(log_.c_str());
  log_.clear();
  if (OutputTransaction* tx = OutputTransaction::current()) {
    tx->adopt(tmp_, path_);  // appears with the command's other outputs
  } else {
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) {
      abort();
      throw InputError(path_, "", "cannot rename the temporary output into place: " + ec.message());
    }
  }
  tmp_.clear();
  finished_ = true;
}

}  // namespace animkit::render
