#include "tests/window/ui_map.h"

#include <chrono>
#include <thread>

#include "tests/support/test_support.h"

namespace lapar::test {

nlohmann::json UiMap::read() const {
  try {
    return nlohmann::json::parse(readText(path_));
  } catch (const std::exception&) {
    return nlohmann::json();
  }
}

bool UiMap::waitFor(const std::function<bool(const nlohmann::json&)>& ready,
                    const std::atomic<bool>& stop) const {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < until && !stop) {
    const nlohmann::json m = read();
    if (m.contains("state") && ready(m)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  return false;
}

cv::Point2d UiMap::onView(double x, double y) const {
  const nlohmann::json v = read()["view"];
  const double s = v["scale"];
  return {v["x"].get<double>() + (x + 0.5) * s, v["y"].get<double>() + (y + 0.5) * s};
}

}  // namespace lapar::test
