#pragma once
// Animated output: frames streamed as raw RGB into the ffmpeg command-line tool, which writes
// an animated GIF (with a palette made from all frames) or an H.264 MP4. The file is written
// under a temporary name and renamed when ffmpeg succeeds, so a failure leaves nothing.
#include <string>

#include "animkit/render/image.h"

namespace animkit::render {

enum class VideoFormat { Gif, Mp4 };

/// .gif or .mp4 by extension; throws InputError(path, "--out", ...) otherwise.
VideoFormat video_format_for(const std::string& path);

/// Empty if an ffmpeg executable is on PATH (or $ANIMKIT_FFMPEG names one), else why not.
std::string ffmpeg_problem();

class VideoWriter {
 public:
  /// Starts ffmpeg. Throws InputError for an unknown extension, a missing ffmpeg, an output
  /// that cannot be created (checked before any frame is rendered), a bad size or fps.
  VideoWriter(const std::string& path, int width, int height, double fps);
  ~VideoWriter();  ///< if finish() was not reached: stops ffmpeg and removes the temporary
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Sends one frame (width × height, as given to the constructor).
  void add_frame(const Image& frame);
  /// Closes the stream, waits for ffmpeg, checks its exit status and renames the output into
  /// place. Throws InputError with ffmpeg's message on failure.
  void finish();
  int frames() const { return frames_; }

 private:
  void abort();
  std::string path_, tmp_, log_;
  int width_ = 0, height_ = 0, frames_ = 0;
  int pipe_fd_ = -1;
  int pid_ = -1;
  bool finished_ = false;
};

}  // namespace animkit::render
