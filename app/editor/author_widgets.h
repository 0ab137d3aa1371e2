#pragma once
// Small Dear ImGui widgets shared by the lesson editor's panels (author_view.cpp,
// author_instruments.cpp): a field that edits the document as one undo step, a combo over
// strings, a section heading, a number box.

#include <imgui.h>

#include <string>
#include <vector>

#include "lesson/format/lesson_document.h"

namespace lapar {

// A widget on a copy of the value at get(lesson), stored back as one edit (one undo step per
// activation: typing a word or dragging a slider is one step).
template <typename T, typename Get, typename Widget>
bool field(LessonDocument& doc, const char* what, Get get, Widget widget) {
  T value = get(const_cast<Lesson&>(doc.lesson()));
  const bool changed = widget(value);
  if (ImGui::IsItemActivated()) doc.beginGesture(what);
  if (changed) doc.edit(what, [&](Lesson& l) { get(l) = value; });
  if (ImGui::IsItemDeactivated()) doc.endGesture();
  return changed;
}

inline bool combo(const char* label, size_t* index, const std::vector<std::string>& items) {
  bool changed = false;
  if (ImGui::BeginCombo(label, items[*index].c_str())) {
    for (size_t i = 0; i < items.size(); ++i)
      if (ImGui::Selectable(items[i].c_str(), i == *index)) {
        *index = i;
        changed = true;
      }
    ImGui::EndCombo();
  }
  return changed;
}

// A heading with a rule under it (ImGui 1.86 has no SeparatorText).
inline void section(const std::string& label) {
  ImGui::Spacing();
  ImGui::TextColored({0.55f, 0.75f, 0.95f, 1}, "%s", label.c_str());
  ImGui::Separator();
}

inline bool numberField(const char* label, double* v, const char* format = "%.2f",
                        double step = 0.1) {
  return ImGui::InputDouble(label, v, step, step * 10, format);
}

}  // namespace lapar
