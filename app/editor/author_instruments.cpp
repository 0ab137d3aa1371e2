// The lesson editor's instruments (AuthorView, author_view.h): one per hand, the detector that
// finds its tip, and for a colour marker the calibration step of `lapar calibrate marker` on
// the frame shown: drag a rectangle inside the band, click the tip; each pick is checked by
// finding the band with the colour sampled, and the band found and the tip it gives are drawn
// over the video (or what is wrong is said) before the lesson changes.
#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <type_traits>

#include "app/editor/author_view.h"
#include "app/editor/author_widgets.h"
#include "app/session/lesson_detectors.h"
#include "app/session/marker_calibration.h"
#include "app/session/tracking_view.h"
#include "media/error.h"

namespace lapar {
namespace {

const char* handName(Hand h) { return h == Hand::kLeft ? "left" : "right"; }

std::string detectorName(const std::optional<DetectorSettings>& d) {
  if (!d) return "shaft geometry";
  if (std::holds_alternative<MarkerDetectorSettings>(*d)) return "colour marker";
  if (std::holds_alternative<ShaftDetectorSettings>(*d)) return "shaft geometry";
  return "trained model";
}

// An optional setting shown with `unset` when the lesson leaves it out. With `positive`, a
// number edited to 0 or below leaves it out again (unknown).
template <typename T, typename Get, typename Widget>
void optionalField(LessonDocument& doc, const char* what, Get get, T unset, Widget widget,
                   bool positive = false) {
  T value = get(const_cast<Lesson&>(doc.lesson())).value_or(unset);
  const bool changed = widget(value);
  if (ImGui::IsItemActivated()) doc.beginGesture(what);
  if (changed)
    doc.edit(what, [&](Lesson& l) {
      if constexpr (std::is_same_v<T, double>) {
        if (positive && value <= 0) return get(l).reset();
      }
      get(l) = value;
    });
  if (ImGui::IsItemDeactivated()) doc.endGesture();
}

// Two numbers side by side, e.g. a range.
bool pairField(const char* label, std::array<double, 2>* v, const char* format) {
  return ImGui::InputScalarN(label, ImGuiDataType_Double, v->data(), 2, nullptr, nullptr, format);
}

}  // namespace

void AuthorView::instrumentsPanel() {
  section("Instruments");
  const Lesson& l = doc_.lesson();
  for (size_t i = 0; i < l.instruments.size(); ++i) {
    const Instrument& in = l.instruments[i];
    const std::string label = in.id + "  (" + handName(in.hand) + " hand, " +
                              detectorName(in.detector) + ")##instrument" + std::to_string(i);
    if (ImGui::Selectable(label.c_str(), instrument_ == static_cast<int>(i))) {
      instrument_ = static_cast<int>(i);
      overlay_ = -1;
    }
    track("instrument." + std::to_string(i));
  }
  if (l.instruments.empty()) ImGui::TextDisabled("None: no tips are tracked. Add one per hand.");
  for (const Hand hand : {Hand::kLeft, Hand::kRight}) {
    const bool taken = std::any_of(l.instruments.begin(), l.instruments.end(),
                                   [&](const Instrument& in) { return in.hand == hand; });
    if (taken) continue;
    const std::string label =
        std::string("+ ") + (hand == Hand::kLeft ? "Left" : "Right") + " hand";
    if (ImGui::Button(label.c_str())) {
      doc_.edit("Add instrument", [&](Lesson& m) { addInstrument(m, hand); });
      instrument_ = static_cast<int>(doc_.lesson().instruments.size()) - 1;
      overlay_ = -1;
    }
    track(std::string("instrument.add_") + handName(hand));
    ImGui::SameLine();
  }
  ImGui::NewLine();
}

void AuthorView::instrumentInspector(int i) {
  const Instrument& in = doc_.lesson().instruments[i];
  section("Instrument");
  ImGui::Text("%s, %s hand", in.id.c_str(), handName(in.hand));
  const bool model = in.detector && std::holds_alternative<ModelDetectorSettings>(*in.detector);
  const bool marker = in.detector && std::holds_alternative<MarkerDetectorSettings>(*in.detector);
  ImGui::TextUnformatted("Tip found by");
  // The first instrument that names a detector picks the tracker's type (lesson_detectors.h).
  if (ImGui::RadioButton("Shaft geometry", !model && !marker) && (model || marker))
    doc_.edit("Change detector", [&](Lesson& l) { l.instruments[i].detector.reset(); });
  track("instrument.detector.shaft");
  ImGui::SameLine();
  if (ImGui::RadioButton("Colour marker", marker) && !marker)
    doc_.edit("Change detector",
              [&](Lesson& l) { l.instruments[i].detector = MarkerDetectorSettings{}; });
  track("instrument.detector.marker");
  if (model) {
    ImGui::SameLine();
    ImGui::RadioButton("Trained model", true);
    ImGui::TextDisabled("%s", std::get<ModelDetectorSettings>(*in.detector).model.src.c_str());
  }
  // The radio buttons may just have changed it.
  const auto& now = doc_.lesson().instruments[i].detector;
  if (now && std::holds_alternative<MarkerDetectorSettings>(*now)) markerInspector(i);
  ImGui::Spacing();
  if (ImGui::Button("Remove instrument")) {
    const std::string id = doc_.lesson().instruments[i].id;
    const std::vector<std::string> users = instrumentUsers(doc_.lesson(), id);
    if (!users.empty()) {
      std::string list;
      for (const std::string& u : users) list += (list.empty() ? "" : ", ") + u;
      status("\"" + id + "\" is used by " + list + ": change those first", true);
    } else {
      doc_.edit("Remove instrument", [&](Lesson& l) { removeInstrument(l, id); });
      instrument_ = -1;
      marker_ = {};  // its pick is of no instrument now
    }
  }
  track("instrument.remove");
}

void AuthorView::markerInspector(int i) {
  const auto settings = [i](Lesson& l) -> MarkerDetectorSettings& {
    return std::get<MarkerDetectorSettings>(*l.instruments[i].detector);
  };
  if (ImGui::Button("Sample the band")) {
    tool_ = AuthorTool::kMarkerBand;
    status("Drag a rectangle inside the instrument's band on the video");
  }
  track("instrument.sample");
  ImGui::SameLine();
  ImGui::BeginDisabled(marker_.instrument != i || !marker_.ok);
  if (ImGui::Button("Place the tip")) {
    tool_ = AuthorTool::kMarkerTip;
    status("Click the instrument's tip on the video");
  }
  ImGui::EndDisabled();
  track("instrument.tip");
  if (marker_.instrument == i && !marker_.message.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text,
                          marker_.ok ? ImVec4{0.55f, 0.85f, 0.55f, 1} : ImVec4{1, 0.55f, 0.45f, 1});
    ImGui::TextWrapped("%s", marker_.message.c_str());
    ImGui::PopStyleColor();
  }
  field<std::array<double, 2>>(
      doc_, "Change hue", [&](Lesson& l) -> std::array<double, 2>& { return settings(l).hue_deg; },
      [](std::array<double, 2>& v) { return pairField("Hue (deg)", &v, "%.0f"); });
  track("marker.hue");
  optionalField(
      doc_, "Change saturation", [&](Lesson & l) -> auto& { return settings(l).saturation; },
      std::array<double, 2>{0.3, 1.0},
      [](std::array<double, 2>& v) { return pairField("Saturation", &v, "%.2f"); });
  optionalField(
      doc_, "Change value", [&](Lesson & l) -> auto& { return settings(l).min_value; }, 0.15,
      [](double& v) { return ImGui::InputDouble("Min value", &v, 0, 0, "%.2f"); });
  optionalField(
      doc_, "Change tip offset", [&](Lesson & l) -> auto& { return settings(l).tip_offset_widths; },
      0.0, [](double& v) { return ImGui::InputDouble("Tip (band widths)", &v, 0, 0, "%.2f"); });
  optionalField(
      doc_, "Change band width", [&](Lesson & l) -> auto& { return settings(l).width_mm; }, 0.0,
      [](double& v) { return ImGui::InputDouble("Band width (mm)", &v, 0, 0, "%.2f"); }, true);
  track("marker.width_mm");
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
  ImGui::TextWrapped(
      "The band width gives the tip's depth when the lesson is played with a "
      "one-camera --calibration (0: unknown).");
  ImGui::PopStyleColor();
}

void AuthorView::calibrateMarkerAt(const cv::Rect& band, const std::optional<cv::Point2d>& tip) {
  const Lesson& l = doc_.lesson();
  if (instrument_ < 0 || instrument_ >= static_cast<int>(l.instruments.size())) return;
  const int i = instrument_;
  const Instrument& in = l.instruments[i];
  TrackingViews views(video_.size());
  const cv::Mat bgr = views.fullBgr(video_.frame());
  marker_.instrument = i;
  marker_.band = band;
  try {
    // The lesson's colours: the other instruments' and this one's old entry (its offset and
    // width are kept when this pick does not measure them).
    const MarkerCalibration c = calibrateMarker(bgr, video_.frame().index, band, tip,
                                                handName(in.hand), 0, markerParamsOf(l));
    MarkerDetectorSettings updated = lessonMarkerSettings(c.colour);
    if (const auto* old =
            in.detector ? std::get_if<MarkerDetectorSettings>(&*in.detector) : nullptr)
      updated.min_area_px = old->min_area_px;
    doc_.edit(tip ? "Place marker tip" : "Sample marker band",
              [&](Lesson& m) { m.instruments[i].detector = updated; });
    marker_.ok = true;
    // In the fields' units; summary() speaks OpenCV's.
    char text[160];
    std::snprintf(text, sizeof text,
                  "Band found at %s (%.1f px wide); tip %.2f band widths beyond it, at %.1f,%.1f",
                  rectText(c.band.box_px).c_str(), c.band.width_px, c.colour.tip_offset_widths,
                  c.tipAt().x, c.tipAt().y);
    marker_.message = text;
    marker_.band_found = c.band.box_px;
    marker_.tip = c.tipAt();
  } catch (const Error& e) {
    marker_.ok = false;
    marker_.message = e.what();
    marker_.tip.reset();
  }
}

void AuthorView::drawMarkerPick() {
  if (marker_.instrument != instrument_ || instrument_ < 0) return;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const auto corner = [&](double x, double y) {
    const cv::Point2d p = toScreen({x, y});
    return ImVec2{static_cast<float>(p.x), static_cast<float>(p.y)};
  };
  const cv::Rect& b = marker_.band;
  dl->AddRect(corner(b.x, b.y), corner(b.x + b.width, b.y + b.height), IM_COL32(255, 230, 80, 255),
              0, 0, 1.5f);
  if (!marker_.ok) return;
  const cv::Rect2d& f = marker_.band_found;
  dl->AddRect(corner(f.x, f.y), corner(f.x + f.width, f.y + f.height), IM_COL32(80, 230, 120, 255),
              0, 0, 2);
  if (!marker_.tip) return;
  const ImVec2 t = corner(marker_.tip->x, marker_.tip->y);
  dl->AddLine({t.x - 9, t.y}, {t.x + 9, t.y}, IM_COL32(80, 230, 120, 255), 2);
  dl->AddLine({t.x, t.y - 9}, {t.x, t.y + 9}, IM_COL32(80, 230, 120, 255), 2);
}

}  // namespace lapar
