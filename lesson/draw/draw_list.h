#pragma once
// DrawList: what to draw over one video frame, as declarative primitives already placed in the
// frame's pixel coordinates. Coordinates are OpenCV's: origin at the top-left, x right, y down,
// the centre of pixel (i, j) at (i, j), so a W x H image spans [-0.5, W - 0.5] x [-0.5, H - 0.5].
// Producers (the LessonPlayer, `lapar render --overlay/--text`, the synthetic scene) decide
// *what*; render/Compositor decides *how*. No GL here.
//
// Items are drawn in order, each blended over what is below it (premultiplied alpha).

#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "media/frame.h"

namespace lapar {

// Straight (not premultiplied) RGBA, 0..1.
struct Color {
  float r = 1, g = 1, b = 1, a = 1;
};

// `c` with its alpha scaled by `opacity`.
inline Color faded(Color c, float opacity) {
  c.a *= opacity;
  return c;
}

// The picture shown by a quad: a still RGBA image or a video frame (I420 planes or a BGR
// image). The compositor keeps one texture per `key` and uploads again when `revision` changes.
struct ImageSource {
  std::string key;
  int64_t revision = 0;
  cv::Mat rgba;  // CV_8UC4, straight alpha; or empty when `frame` is used
  Frame frame;
  int width() const { return rgba.empty() ? frame.width() : rgba.cols; }
  int height() const { return rgba.empty() ? frame.height() : rgba.rows; }
};

// A picture mapped onto four arbitrary corners with projective-correct texturing.
struct QuadItem {
  ImageSource image;
  // Where the top-left, top-right, bottom-right and bottom-left corners of `source_uv` land.
  std::array<cv::Point2f, 4> corners;
  cv::Rect2f source_uv{0, 0, 1, 1};  // the part of the image shown, normalised 0..1
  float opacity = 1.0f;
  // Smooth edges. Off for quads that tile a larger picture, where blended edges would show seams.
  bool antialias = true;
};

// An anti-aliased polyline; dashes follow the arc length.
struct PolylineItem {
  std::vector<cv::Point2f> points;
  bool closed = false;
  Color color;
  float width_px = 2.0f;
  float dash_px = 0.0f;         // 0 = solid
  float gap_px = 0.0f;
  float dash_offset_px = 0.0f;  // shifts the dash pattern along the line (animation)
};

enum class TextAlign { kLeft, kCenter, kRight };

// One or more lines of UTF-8 text ('\n' breaks lines). `position` is the top-left corner of the
// text box for kLeft, its top centre for kCenter, its top-right corner for kRight.
struct TextItem {
  std::string utf8;
  cv::Point2f position;
  float size_px = 24.0f;        // em size in frame pixels
  Color color;
  Color background{0, 0, 0, 0}; // box behind the text; transparent = none
  float padding_px = 0.0f;
  TextAlign align = TextAlign::kLeft;
};

// A filled rectangle with rounded corners (HUD panels, highlighted target regions), in frame
// pixels: `rect` spans pixel edges, as pixelRectCorners does.
struct RectItem {
  cv::Rect2f rect;
  Color fill{0, 0, 0, 0.5f};
  float corner_radius_px = 0.0f;
};

// A glTF model (the file, loaded and kept by the compositor) posed in the camera frame: OpenCV
// axes (x right, y down, z forward) in millimetres, projected with the frame's intrinsics and
// depth-tested against the list's other models. glTF's metres are the caller's to scale.
struct ModelItem {
  std::string file;
  cv::Matx44f model_to_camera = cv::Matx44f::eye();
  cv::Matx33d camera_matrix = cv::Matx33d::eye();  // of the frame, in frame pixels
  int animation = -1;  // index into the model's animations; -1: rest pose
  double time_s = 0;   // animation time (loops)
  float opacity = 1.0f;
};

using DrawItem = std::variant<QuadItem, PolylineItem, TextItem, RectItem, ModelItem>;

struct DrawList {
  int64_t pts_us = 0;
  std::vector<DrawItem> items;
};

// Axis-aligned bounds of what an item can touch, in frame pixels (conservative; text and model
// bounds need the font or the model, so the compositor computes those itself and this returns
// an empty rect).
cv::Rect2f itemBounds(const DrawItem& item);

// The corners of an axis-aligned rectangle, in QuadItem order.
std::array<cv::Point2f, 4> rectCorners(const cv::Rect2f& rect);

// The outer corners of the pixels x..x+w-1, y..y+h-1 (a user's "x,y,w,h" rectangle).
std::array<cv::Point2f, 4> pixelRectCorners(int x, int y, int w, int h);

}  // namespace lapar
