// A trial's recorded history as a video (forage-sim replay --out FILE.mp4 or
// FILE.gif): each video frame is the PNG renderer's picture of the trial at
// that moment (svg_render.h), rasterised in-process by librsvg and encoded
// by Debian's ffmpeg.
#ifndef FORAGE_WORKER_REPORTS_VIDEO_FILE_H_
#define FORAGE_WORKER_REPORTS_VIDEO_FILE_H_

#include <string>

#include "forage/sim_core/trajectory.h"

namespace forage::worker {

struct VideoOptions {
  double frames_per_second = 25.0;  // of the video
  double speed_up = 20.0;           // simulated seconds per second of video
  std::string title;                // printed in each frame's corner
};

// Whether `path` names a video forage writes (.mp4 or .gif).
bool IsVideoPath(const std::string& path);

// The simulated time between two video frames, s.
inline double VideoFrameSeconds(const VideoOptions& o) { return o.speed_up / o.frames_per_second; }

// Writes `trajectory` to `path` (.mp4: H.264, .gif: a palette of its own),
// one video frame per recorded frame: record the trajectory every
// VideoFrameSeconds(options). Replaces `path` whole or leaves it as it was.
// False with *error naming what failed (ffmpeg missing, an encoder error).
bool WriteVideo(const sim::Trajectory& trajectory, const VideoOptions& options,
                const std::string& path, std::string* error);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_REPORTS_VIDEO_FILE_H_
