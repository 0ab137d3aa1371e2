#pragma once
// The JSON a window under test writes whenever its state changes (`--ui-map`; renamed into
// place, so it is read whole): read, waited on, and used to aim the clicks at frame pixels, so
// a test waits for the window instead of sleeping blindly.

#include <atomic>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core/types.hpp>

namespace lapar::test {

class UiMap {
 public:
  explicit UiMap(std::filesystem::path path) : path_(std::move(path)) {}
  const std::filesystem::path& path() const { return path_; }
  nlohmann::json read() const;  // {} while there is none
  // Polls until `ready` holds for a map that has a "state" (true), or `stop` is set or 30 s
  // pass (false).
  bool waitFor(const std::function<bool(const nlohmann::json&)>& ready,
               const std::atomic<bool>& stop) const;
  // Window coordinates of a frame pixel (centres at integers), from the map's "view": x, y
  // and scale.
  cv::Point2d onView(double x, double y) const;

 private:
  std::filesystem::path path_;
};

}  // namespace lapar::test
