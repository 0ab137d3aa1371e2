#pragma once
// StorageReader: reads an OpenCV FileStorage file (YAML or XML: camera and stereo calibrations,
// marker colours, trained tip detectors) and turns every problem into a lapar::Error that says
// the file, the line and what was expected ("stereo.yml:7: M1: expected a 3x3 matrix, got
// 3x1"). OpenCV's own parser messages are reworded the same way.
//
// Expected usage:
//   StorageReader in(path, "a stereo calibration");
//   cv::Matx33d m1 = in.matx33("M1");
//   int w = in.integer("image_width", 1, 100000);
//
// It does NOT write files (cv::FileStorage does that directly) and knows no key names itself.

#include <filesystem>
#include <optional>
#include <string>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/persistence.hpp>

namespace lapar {

class StorageReader {
 public:
  // what: how messages call the file's content ("a camera calibration"). Throws lapar::Error.
  StorageReader(const std::filesystem::path& path, const std::string& what);

  const std::string& path() const { return path_; }
  bool has(const std::string& key) const;
  cv::FileNode node(const std::string& key) const;  // none when missing

  // Required values; each checks type and range and fails with the key's line.
  cv::Mat matrix(const std::string& key, int rows, int cols) const;  // CV_64F; -1 = any size
  cv::Matx33d matx33(const std::string& key) const { return cv::Matx33d(matrix(key, 3, 3)); }
  // A 1xN or Nx1 vector of min_size..max_size numbers.
  std::vector<double> vector(const std::string& key, int min_size, int max_size) const;
  double number(const std::string& key, double min, double max) const;
  int integer(const std::string& key, int min, int max) const;
  std::string text(const std::string& key) const;
  std::optional<double> optionalNumber(const std::string& key, double min, double max) const;

  // The same checks for a node inside a sequence or map (key names it in messages).
  double number(const cv::FileNode& node, const std::string& key, double min, double max) const;
  std::string text(const cv::FileNode& node, const std::string& key) const;

  // "file:line: key: what" (the line where key first appears, when it can be found).
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  int lineOf(const std::string& key) const;
  std::string path_;
  std::string content_;
  cv::FileStorage storage_;
};

// Opens path for writing (FileStorage YAML unless the name ends in .xml). Throws lapar::Error.
cv::FileStorage openStorageForWriting(const std::filesystem::path& path);

}  // namespace lapar
