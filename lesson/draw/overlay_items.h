#pragma once
// DrawList items of one lesson overlay, placed by a FrameMapping: outlines (polyline, polygon,
// circle, arrow; dashes, marching-dash and pulse animations), text, pictures' quads and the
// highlighted targets. Sizes given in reference-frame pixels scale with the mapping. Pure:
// the LessonPlayer decides what is shown and how opaque; these only say where and how.

#include <optional>
#include <string>

#include <opencv2/core/mat.hpp>

#include "lesson/draw/draw_list.h"
#include "lesson/format/lesson.h"
#include "lesson/player/lesson_placement.h"

namespace lapar {

struct ItemStyle {
  FrameMapping mapping;
  float opacity = 1;    // everything's alpha is multiplied by it
  double time_s = 0;    // for animations: the lesson clock since the overlay appeared
};

// The pulse animation's alpha factor at t_s (1 at t = 0, down to 0.25 mid-period).
float pulseFactor(double t_s, double period_s);

void appendOutline(const OutlineOverlay& outline, const ItemStyle& style, DrawList& out);
void appendText(const TextOverlay& text, const ItemStyle& style, DrawList& out);
// The quad of a video or image (its picture is left for the caller), or nullopt when it would
// fold or cross the horizon.
std::optional<QuadItem> pictureQuad(const Placement& placement, const ItemStyle& style);
// The target's fill (a quad showing `fill_image`, see targetFillImage) and its border.
void appendTarget(const TargetOverlay& overlay, const LessonTarget& target,
                  const ImageSource& fill_image, const ItemStyle& style, DrawList& out);
// The target's region rasterised into its bounding box, in the overlay's fill colour; `key`
// names the texture (one per overlay).
ImageSource targetFillImage(const TargetOverlay& overlay, const LessonTarget& target,
                            const std::string& key);

}  // namespace lapar
