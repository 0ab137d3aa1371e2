#pragma once
// What the trainee sees of an anchor: bench/eval_anchors' lesson-render measure. A sequence is
// written as a video, with a lesson that pins a small ring of its own colour to each anchor's
// point; `lapar render --lesson` (the real command, as a user runs it) renders it, and the
// rings are found again in the output by colour. An anchor-frame counts while the anchor's point
// is in the picture; it is "shown" when at least `min_ring_fraction` of the ring's pixels in
// the picture carry its colour, "right" when their centroid is within 24 px of where the ring
// belongs, and "wrong" beyond.
//
// On the same video, `lapar track --input V --anchors anchors.json --output tracks.csv` (the
// independent evaluation's protocol) is scored too: tracking and within 24 px of the truth, or
// tracking further off, over the same anchor-frames.
//
// Evaluation only: never used by the tests.

#include <cstdint>
#include <string>

#include "bench/eval_anchors_scenes.h"

namespace lapar {

struct RenderMeasureOptions {
  std::string lapar;       // the lapar executable
  std::string work_dir;    // a folder for the video, the lesson and the output (kept)
  double ring_radius_px = 10;
  int ring_width_px = 4;
  double min_ring_fraction = 0.4;
  int input_crf = 16;      // x264 quality of the input video (a recording, not lossless)
  bool log_failures = false;  // one stderr line per anchor-frame not shown at its place
};

struct RenderScore {
  int64_t counted = 0;  // anchor-frames with the anchor's point in the picture
  int64_t right = 0;    // ... with its ring shown within 24 px of its place
  int64_t wrong = 0;    // ... with its ring shown further away
  int64_t frames = 0;   // frames rendered
  double render_s = 0;  // wall time of `lapar render`
  int64_t track_right = 0;  // `lapar track`: tracking within 24 px
  int64_t track_wrong = 0;  // ... tracking further off

  void merge(const RenderScore& o);
  double rightRate() const { return counted ? double(right) / counted : 0.0; }
  double wrongRate() const { return counted ? double(wrong) / counted : 0.0; }
  double trackRightRate() const { return counted ? double(track_right) / counted : 0.0; }
  double trackWrongRate() const { return counted ? double(track_wrong) / counted : 0.0; }
};

// Consumes `seq`. Throws lapar::Error when the render fails (with its log's path).
RenderScore measureLessonRender(EvalSequence& seq, const RenderMeasureOptions& options);

}  // namespace lapar
