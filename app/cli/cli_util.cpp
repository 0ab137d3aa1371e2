#include "app/cli/cli_util.h"

#include <cerrno>
#include <cstdlib>
#include <sstream>

#include "media/error.h"

namespace lapar {

std::vector<double> parseNumbers(const std::string& option, const std::string& text,
                                 size_t min_count, size_t max_count) {
  std::vector<double> values;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, ',')) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || end == part.c_str() || *end != '\0' || errno == ERANGE)
      throw UsageError(option + " '" + text + "': '" + part + "' is not a number");
    values.push_back(v);
  }
  if (values.size() < min_count || values.size() > max_count) {
    const std::string want = min_count == max_count
                                 ? std::to_string(min_count)
                                 : std::to_string(min_count) + " to " + std::to_string(max_count);
    throw UsageError(option + " '" + text + "': expected " + want + " comma-separated numbers");
  }
  return values;
}

cv::Size parseSize(const std::string& option, const std::string& text) {
  const auto x = text.find('x');
  int w = 0, h = 0;
  char tail = 0;
  if (x == std::string::npos ||
      std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0)
    throw UsageError(option + " '" + text + "': expected WIDTHxHEIGHT, e.g. 1920x1080");
  if (w % 2 || h % 2 || w > 16384 || h > 16384)
    throw UsageError(option + " '" + text + "': width and height must be even and at most 16384");
  return {w, h};
}

cv::Rect parseRect(const std::string& option, const std::string& text) {
  const auto v = parseNumbers(option, text, 4, 4);
  if (v[2] <= 0 || v[3] <= 0)
    throw UsageError(option + " '" + text + "': width and height must be positive");
  return {static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]),
          static_cast<int>(v[3])};
}

}  // namespace lapar
