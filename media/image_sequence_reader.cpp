#include "media/image_sequence_reader.h"

#include <algorithm>
#include <cctype>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "media/message_text.h"

namespace lapar {

namespace fs = std::filesystem;

namespace {

constexpr Rational kDefaultRate{30, 1};


// A file-name pattern with one printf integer conversion: prefix %d / %Nd / %0Nd suffix.
struct NamePattern {
  std::string prefix;
  std::string suffix;
  size_t min_digits = 1;

  // The number in `name`, or -1 when the name does not match.
  int64_t numberIn(const std::string& name) const {
    if (name.size() < prefix.size() + suffix.size() + min_digits) return -1;
    if (name.compare(0, prefix.size(), prefix) != 0) return -1;
    if (name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return -1;
    const std::string digits =
        name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (digits.size() < min_digits || digits.size() > 18) return -1;
    if (!std::all_of(digits.begin(), digits.end(),
                     [](unsigned char c) { return std::isdigit(c); })) {
      return -1;
    }
    return std::stoll(digits);
  }
};

NamePattern parseNamePattern(const std::string& spec, const std::string& name) {
  NamePattern pattern;
  std::string* part = &pattern.prefix;
  int conversions = 0;
  for (size_t i = 0; i < name.size(); ++i) {
    if (name[i] != '%') {
      *part += name[i];
      continue;
    }
    if (i + 1 < name.size() && name[i + 1] == '%') {
      *part += '%';
      ++i;
      continue;
    }
    size_t j = i + 1;
    while (j < name.size() && std::isdigit(static_cast<unsigned char>(name[j]))) ++j;
    if (j >= name.size() || name[j] != 'd') {  // not an integer conversion
      conversions = -1;
      break;
    }
    const std::string width = name.substr(i + 1, j - i - 1);
    const bool zero_padded = !width.empty() && width[0] == '0';
    pattern.min_digits = zero_padded ? std::max<size_t>(1, std::stoul(width)) : 1;
    part = &pattern.suffix;
    ++conversions;
    i = j;
  }
  if (conversions != 1 || part != &pattern.suffix) {
    throw UsageError("image sequence " + inQuotes(spec) +
                     ": the file name needs exactly one integer conversion such as %04d");
  }
  return pattern;
}

// Every file the pattern matches, in numeric order, so the start number (0, 1 or any other)
// is simply the first one there; gaps in the numbering are skipped.
std::vector<fs::path> filesMatching(const std::string& spec) {
  const fs::path spec_path(spec);
  const fs::path folder = spec_path.has_parent_path() ? spec_path.parent_path() : fs::path(".");
  const NamePattern pattern = parseNamePattern(spec, spec_path.filename().string());
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw Error("image sequence " + inQuotes(spec) + ": folder " + inQuotes(folder) +
                " does not exist");
  }
  std::vector<std::pair<int64_t, fs::path>> numbered;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const int64_t number = pattern.numberIn(entry.path().filename().string());
    if (number >= 0 && entry.is_regular_file(ec)) numbered.emplace_back(number, entry.path());
  }
  if (numbered.empty())
    throw Error("image sequence " + inQuotes(spec) + ": no file matches the pattern");
  std::sort(numbered.begin(), numbered.end());
  std::vector<fs::path> files;
  for (auto& [number, path] : numbered) files.push_back(std::move(path));
  return files;
}

std::vector<fs::path> imagesInFolder(const fs::path& folder) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string ext = lowercase(entry.path().extension().string());
    const bool image = ext == ".png" || ext == ".jpg" || ext == ".jpeg";
    if (image && entry.is_regular_file(ec)) files.push_back(entry.path());
  }
  if (ec) throw Error("image folder " + inQuotes(folder) + ": " + ec.message());
  if (files.empty())
    throw Error("image folder " + inQuotes(folder) + ": no PNG or JPEG images in it");
  std::sort(files.begin(), files.end());
  return files;
}

cv::Mat loadImage(const std::string& spec, const fs::path& file, size_t index) {
  try {
    return readImage(file, PixelFormat::kBgr8);
  } catch (const Error& e) {
    throw Error("image sequence " + inQuotes(spec) + ": cannot decode image " + inQuotes(file) +
                " (frame " + std::to_string(index) + "): " + e.what());
  }
}

// OpenCV's BGR -> I420 is BT.601 limited range (Y = 16 + 0.257 R + 0.504 G + 0.098 B) and wants
// even sizes: odd ones are padded by one replicated column / row and the planes cropped back.
YuvPlanes toI420(const cv::Mat& bgr) {
  cv::Mat even = bgr;
  const int pad_x = bgr.cols % 2;
  const int pad_y = bgr.rows % 2;
  if (pad_x || pad_y) cv::copyMakeBorder(bgr, even, 0, pad_y, 0, pad_x, cv::BORDER_REPLICATE);
  auto i420 = std::make_shared<cv::Mat>();
  cv::cvtColor(even, *i420, cv::COLOR_BGR2YUV_I420);
  const int w = even.cols;
  const int h = even.rows;
  uint8_t* u = i420->data + static_cast<size_t>(w) * h;
  uint8_t* v = u + static_cast<size_t>(w / 2) * (h / 2);
  YuvPlanes planes;
  planes.y = (*i420)(cv::Rect(0, 0, bgr.cols, bgr.rows));
  planes.u = cv::Mat(h / 2, w / 2, CV_8UC1, u, w / 2);
  planes.v = cv::Mat(h / 2, w / 2, CV_8UC1, v, w / 2);
  planes.matrix = YuvMatrix::kBt601;
  planes.range = YuvRange::kLimited;
  planes.owner = std::move(i420);
  return planes;
}

int64_t ptsUsForIndex(int64_t index, Rational rate) {
  const int64_t numerator = index * 1000000 * rate.den;
  return (numerator + rate.num / 2) / rate.num;
}

}  // namespace

std::unique_ptr<ImageSequenceReader> ImageSequenceReader::open(const std::string& pattern_or_folder,
                                                               const SourceOptions& options) {
  std::error_code ec;
  std::vector<fs::path> files;
  if (pattern_or_folder.find('%') != std::string::npos && !fs::exists(pattern_or_folder, ec)) {
    files = filesMatching(pattern_or_folder);
  } else if (fs::is_directory(pattern_or_folder, ec)) {
    files = imagesInFolder(pattern_or_folder);
  } else {
    throw Error("image sequence " + inQuotes(pattern_or_folder) +
                ": neither a folder nor a printf pattern such as img_%04d.png");
  }
  SourceOptions resolved = options;
  if (!resolved.frame_rate.valid()) resolved.frame_rate = kDefaultRate;
  return std::unique_ptr<ImageSequenceReader>(
      new ImageSequenceReader(pattern_or_folder, std::move(files), resolved));
}

ImageSequenceReader::ImageSequenceReader(const std::string& spec, std::vector<fs::path> files,
                                         const SourceOptions& options)
    : files_(std::move(files)), options_(options) {
  info_.path = spec;
  const cv::Mat first = loadImage(spec, files_[0], 0);
  info_.container = "image sequence";
  const std::string ext = lowercase(files_[0].extension().string());
  info_.codec = ext == ".jpg" || ext == ".jpeg" ? "mjpeg" : ext.empty() ? "image" : ext.substr(1);
  info_.pixel_format = "bgr24";
  info_.width = first.cols;
  info_.height = first.rows;
  info_.frame_rate = options_.frame_rate;
  info_.time_base = Rational{options_.frame_rate.den, options_.frame_rate.num};
  info_.frame_count = static_cast<int64_t>(files_.size());
  info_.duration_us = ptsUsForIndex(info_.frame_count, options_.frame_rate);
  info_.matrix = YuvMatrix::kBt601;  // what toI420 produces
  info_.range = YuvRange::kLimited;
}

std::optional<Frame> ImageSequenceReader::read() {
  if (next_ >= files_.size()) return std::nullopt;
  const size_t index = next_++;
  const cv::Mat bgr = loadImage(info_.path, files_[index], index);
  if (bgr.cols != info_.width || bgr.rows != info_.height) {
    throw Error("image sequence " + inQuotes(info_.path) + ": image " + inQuotes(files_[index]) +
                " is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + " but " +
                inQuotes(files_[0]) + " (the first image) is " + std::to_string(info_.width) + "x" +
                std::to_string(info_.height));
  }
  Frame frame;
  frame.index = static_cast<int64_t>(index);
  frame.pts_us = ptsUsForIndex(frame.index, options_.frame_rate);
  if (options_.want_image) {
    if (options_.image_format == PixelFormat::kRgba8) {
      cv::cvtColor(bgr, frame.image, cv::COLOR_BGR2RGBA);
    } else {
      frame.image = bgr;
    }
  }
  if (options_.want_yuv) frame.yuv = toI420(bgr);
  return frame;
}

const StreamInfo& ImageSequenceReader::info() const { return info_; }

}  // namespace lapar
