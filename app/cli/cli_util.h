#pragma once
// Parsing helpers shared by the subcommands: "WxH", "x,y,w,h", comma-separated numbers. Each
// throws lapar::UsageError naming the option and what was expected.

#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

namespace lapar {

cv::Size parseSize(const std::string& option, const std::string& text);          // "1280x720"
cv::Rect parseRect(const std::string& option, const std::string& text);          // "x,y,w,h"
std::vector<double> parseNumbers(const std::string& option, const std::string& text,
                                 size_t min_count, size_t max_count);            // "1,2.5,3"

}  // namespace lapar
