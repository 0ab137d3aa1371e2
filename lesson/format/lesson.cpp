#include "lesson/format/lesson.h"

#include <algorithm>
#include <set>

#include "lesson/format/lesson_names.h"

namespace lapar {
namespace {

template <typename T>
const T* findById(const std::vector<T>& items, const std::string& id) {
  for (const T& item : items)
    if (item.id == id) return &item;
  return nullptr;
}

template <typename E>
std::string nameOf(const std::vector<std::string>& names, E value) {
  const auto i = static_cast<size_t>(value);
  return i < names.size() ? names[i] : "unknown";
}

std::vector<std::string> makeKeyNames() {
  std::vector<std::string> keys;
  for (char c = 'a'; c <= 'z'; ++c) keys.emplace_back(1, c);
  for (char c = '0'; c <= '9'; ++c) keys.emplace_back(1, c);
  for (const char* k : {"space", "enter", "tab", "backspace", "left", "right", "up", "down",
                        "page_up", "page_down", "home", "end"})
    keys.emplace_back(k);
  for (int i = 1; i <= 12; ++i) {
    std::string f = "f";  // (not a + chain: GCC 12 warns falsely there)
    f += std::to_string(i);
    keys.push_back(f);
  }
  return keys;
}

}  // namespace

const AnchorSpec* Lesson::findAnchor(const std::string& id) const { return findById(anchors, id); }
const LessonTarget* Lesson::findTarget(const std::string& id) const {
  return findById(targets, id);
}
const Instrument* Lesson::findInstrument(const std::string& id) const {
  return findById(instruments, id);
}

const Instrument* Lesson::dominantInstrument() const {
  for (const Instrument& i : instruments)
    if (i.hand == dominant_hand) return &i;
  return nullptr;
}

int Lesson::stepIndex(const std::string& id) const {
  for (size_t i = 0; i < steps.size(); ++i)
    if (steps[i].id == id) return static_cast<int>(i);
  return -1;
}

std::vector<std::filesystem::path> Lesson::mediaFiles() const {
  std::set<std::filesystem::path> files{reference_image.path};
  for (const Instrument& i : instruments)
    if (i.detector)
      if (const auto* m = std::get_if<ModelDetectorSettings>(&*i.detector))
        files.insert(m->model.path);
  auto add = [&](const std::vector<Overlay>& list) {
    for (const Overlay& o : list) {
      if (const auto* v = std::get_if<VideoOverlay>(&o.content)) files.insert(v->media.path);
      if (const auto* im = std::get_if<ImageOverlay>(&o.content)) files.insert(im->media.path);
      if (const auto* m = std::get_if<Model3dOverlay>(&o.content)) files.insert(m->media.path);
    }
  };
  add(overlays);
  for (const LessonStep& s : steps) add(s.overlays);
  files.erase(std::filesystem::path());
  return {files.begin(), files.end()};
}

cv::Point2d screenToFrame(const cv::Point2d& p, cv::Size reference, cv::Size frame) {
  if (reference.width <= 0 || reference.height <= 0) return p;
  // Pixel edges (-0.5 and size - 0.5) map onto pixel edges.
  const double sx = static_cast<double>(frame.width) / reference.width;
  const double sy = static_cast<double>(frame.height) / reference.height;
  return {(p.x + 0.5) * sx - 0.5, (p.y + 0.5) * sy - 0.5};
}

std::string toString(LessonLevel v) { return nameOf(lesson_names::kLevels, v); }
std::string toString(Hand v) { return nameOf(lesson_names::kHands, v); }
std::string toString(OutlineShape v) { return nameOf(lesson_names::kShapes, v); }
std::string toString(Animation v) { return nameOf(lesson_names::kAnimations, v); }
std::string toString(HudWidget v) { return nameOf(lesson_names::kHudWidgets, v); }
std::string toString(HudCorner v) { return nameOf(lesson_names::kCorners, v); }
std::string toString(MetricScope v) { return nameOf(lesson_names::kScopes, v); }

std::string typeName(const OverlayContent& content) {
  return lesson_names::kOverlayTypes[content.index()];
}
std::string typeName(const Trigger& trigger) {
  return lesson_names::kTriggerTypes[trigger.index()];
}

const std::vector<std::string>& lessonKeyNames() {
  static const std::vector<std::string> kKeys = makeKeyNames();
  return kKeys;
}

}  // namespace lapar
