#pragma once
// Text helpers: paths and sizes the way lapar's messages write them ("dir/file.mp4",
// 640x480), and case-blind names.

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>
#include <string_view>

#include <opencv2/core/types.hpp>

namespace lapar {

inline std::string inQuotes(std::string_view s) {
  std::string text = "\"";  // (not a + chain: GCC 12 warns falsely there)
  text += s;
  text += '"';
  return text;
}
inline std::string inQuotes(const std::string& s) { return inQuotes(std::string_view(s)); }
inline std::string inQuotes(const char* s) { return inQuotes(std::string_view(s)); }
inline std::string inQuotes(const std::filesystem::path& path) { return inQuotes(path.string()); }

// ASCII lower case, for names compared without case (file extensions, codecs).
inline std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

inline std::string sizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}
inline std::string sizeText(cv::Size s) { return sizeText(s.width, s.height); }

}  // namespace lapar
