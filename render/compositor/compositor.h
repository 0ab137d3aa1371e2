#pragma once
// Compositor: draws one output frame, always into FBOs: the video background (Y'CbCr to RGB in
// a shader, fitted with its aspect ratio when the output size differs), then a DrawList into a
// premultiplied overlay layer (projective quads, anti-aliased polylines, text), and composes
// them as RGBA (window, snapshots) and/or I420 planes (the encoder).
//
// Expected usage, on the thread whose GL context is current:
//   Compositor compositor({.width = 1920, .height = 1080});
//   compositor.beginFrame(video_frame);       // background, sets the DrawList coordinates
//   compositor.draw(draw_list);               // frame pixels, mapped to the output by the fit
//   compositor.composeI420();                 // then I420Readback::submit(compositor)
//
// The export fast path: when the background is I420 of the output's size and colour tags, its
// planes go straight into the output planes and the overlay is blended over them in Y'CbCr only
// where it drew something, so untouched video passes through bit for bit; with blend_on_cpu
// that blend happens on the CPU, in I420Readback.
// Does NOT decide what to draw (lesson/ does), and owns no context or window.

#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "lesson/draw/draw_list.h"
#include "media/frame.h"
#include "render/gl/gl_objects.h"

namespace lapar {

struct CompositorOptions {
  int width = 0;   // output size; even
  int height = 0;
  Color letterbox{0, 0, 0, 1};               // outside the fitted background, and with none
  YuvMatrix output_matrix = YuvMatrix::kBt709;
  YuvRange output_range = YuvRange::kLimited;
  std::string font = "DejaVu Sans";          // fontconfig family or a font file
  // False when only composeI420 is used (export): then opaque video quads that nothing drawn
  // before them overlaps go straight into the output planes, skipping the RGBA overlay.
  bool rgba_output = true;
  // Export: on the fast path composeI420 leaves the video on the CPU and I420Readback blends
  // the overlay's dirty rectangles, read back alone, into a copy of the frame's own planes
  // (render/compositor/overlay_blend.h): the video is never uploaded, converted or read back, and GL
  // shades only the overlay. Video quads then pass through the 8-bit RGB overlay like any item
  // (out-of-gamut chroma clamps), and plane() is not this frame's. Off: all of it on the GPU.
  bool blend_on_cpu = false;
};

// What composeI420 leaves for the CPU when CompositorOptions::blend_on_cpu applies.
struct CpuComposite {
  YuvPlanes background;         // the frame's planes, untouched
  std::vector<cv::Rect> rects;  // where the overlay layer holds something (even-aligned)
  cv::Matx44f rgb_to_yuv;       // the output's conversion (rgbToYuvMatrix)
};

struct CompositorStats {
  int64_t frames = 0;
  int64_t fast_path_frames = 0;   // composeI420 calls that passed the video through
  int64_t skipped_items = 0;      // degenerate quads (collinear or folded corners)
  int64_t direct_quads = 0;       // video quads drawn straight into the output planes
  int64_t direct_rects = 0;       // filled (rounded) rectangles drawn straight into them
  int64_t blended_px = 0;         // overlay pixels blended into the planes (dirty area)
};

// Maps frame pixels onto output pixels (both OpenCV convention): out = scale * (p + 0.5) +
// offset - 0.5, the background fitted into the output with its aspect ratio.
struct FrameFit {
  double scale = 1.0;
  cv::Point2d offset;
  cv::Size frame;
  cv::Point2f toOutput(cv::Point2f p) const;
  cv::Rect2d outputRect() const;  // the frame's area in output pixels (edges, not centres)
};
FrameFit fitFrame(cv::Size frame, cv::Size output);

class Compositor {
 public:
  explicit Compositor(const CompositorOptions& options);
  ~Compositor();
  Compositor(const Compositor&) = delete;
  Compositor& operator=(const Compositor&) = delete;

  // Starts a frame over a video frame (I420 planes or a BGR/RGBA image).
  void beginFrame(const Frame& background);
  // Starts a frame with no video: the letterbox colour under a frame of this size.
  void beginFrame(cv::Size frame_size);
  // Starts a frame over an opaque, output-sized RGBA texture (a GPU-side picture, e.g. an
  // earlier pass). It must stay alive until the frame is composed.
  void beginFrame(const gl::Texture& picture);
  // Uploads the background now (composeI420 / composeRgba do it when it has not been done);
  // separate so pipelines can time it.
  void uploadBackground();
  // Draws items into the overlay layer, in order. Call any number of times per frame.
  void draw(const DrawList& list);

  // The composite as RGBA8 in an output-sized texture (row 0 = top of the picture).
  const gl::Texture& composeRgba();
  // The composite as I420 in three R8 textures (Y, then U and V at half size).
  void composeI420();
  // Converts an opaque, output-sized RGBA picture (e.g. a post-processed composeRgba result)
  // into the I420 planes, ignoring the background and the overlay layer.
  void composeI420(const gl::Texture& picture);
  const gl::Texture& plane(int index) const;
  // The premultiplied overlay layer as drawn so far this frame (for post-processing passes).
  const gl::Texture& overlay() const;
  const gl::Framebuffer& planeFramebuffer(int index) const;
  // After composeI420: set when this frame's overlay is to be blended on the CPU; read its
  // rectangles from overlayFramebuffer() before the next beginFrame.
  std::optional<CpuComposite> cpuComposite() const;
  const gl::Framebuffer& overlayFramebuffer() const;

  // Synchronous readback of composeRgba's result (tests, snapshots): CV_8UC4 RGBA, top row first.
  cv::Mat readRgba();
  // Draws the last composeRgba result into the bound framebuffer (a window), fitted, flipped.
  void present(int window_width, int window_height);

  const FrameFit& fit() const;
  cv::Size outputSize() const;
  const CompositorStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lapar
