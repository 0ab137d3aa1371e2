#include "tracking/storage_file.h"

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include <opencv2/core.hpp>

#include "media/error.h"

namespace lapar {
namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// OpenCV's parser says "... in function 'file.yml(8): Incorrect indentation'": keep the line and
// the reason, drop the source location of OpenCV itself.
std::string parserMessage(const std::string& path, const cv::Exception& e) {
  static const std::regex kWithLine(R"(\((\d+)\): ([^'\n]*))");
  std::smatch m;
  if (std::regex_search(e.msg, m, kWithLine))
    return path + ":" + m[1].str() + ": " + m[2].str();
  return path + ": " + (e.err.empty() ? e.msg : e.err);
}

std::string shapeText(const cv::Mat& m) {
  return std::to_string(m.rows) + "x" + std::to_string(m.cols);
}

std::string describeNode(const cv::FileNode& n) {
  if (n.isNone()) return "nothing";
  if (n.isInt() || n.isReal()) return "a number";
  if (n.isString()) return "the text \"" + n.string() + "\"";
  if (n.isSeq()) return "a list";
  if (n.isMap()) return "a map";
  return "something else";
}

}  // namespace

StorageReader::StorageReader(const std::filesystem::path& path, const std::string& what)
    : path_(path.string()) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(path_ + ": cannot open " + what + ": no such file");
  content_ = readText(path_);
  if (content_.find_first_not_of(" \t\r\n") == std::string::npos)
    throw Error(path_ + ": the file is empty; expected " + what + " (OpenCV YAML or XML)");
  try {
    storage_.open(path_, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw Error(parserMessage(path_, e) + " (expected " + what + " in OpenCV YAML or XML)");
  }
  if (!storage_.isOpened() || !storage_.root().isMap())
    throw Error(path_ + ": not an OpenCV YAML or XML file (expected " + what +
                ", starting with %YAML:1.0 or <opencv_storage>)");
}

int StorageReader::lineOf(const std::string& key) const {
  std::stringstream stream(content_);
  std::string line;
  const std::string xml = "<" + key;
  const std::regex yaml("(^|[\\s{,])" + key + "\\s*:");
  for (int number = 1; std::getline(stream, line); ++number)
    if (line.find(xml) != std::string::npos || std::regex_search(line, yaml)) return number;
  return 0;
}

void StorageReader::fail(const std::string& key, const std::string& what) const {
  const int line = lineOf(key);
  throw Error(path_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + key +
              ": " + what);
}

bool StorageReader::has(const std::string& key) const { return !node(key).isNone(); }

cv::FileNode StorageReader::node(const std::string& key) const { return storage_[key]; }

cv::Mat StorageReader::matrix(const std::string& key, int rows, int cols) const {
  const cv::FileNode n = node(key);
  const std::string expected =
      "expected a " + (rows > 0 ? std::to_string(rows) : std::string("N")) + "x" +
      (cols > 0 ? std::to_string(cols) : std::string("M")) + " matrix";
  if (n.isNone()) fail(key, "missing; " + expected);
  cv::Mat m;
  try {
    if (n.isSeq()) {
      std::vector<double> values;
      n >> values;
      m = cv::Mat(values, true).reshape(1, 1);
    } else if (n.isMap()) {
      n >> m;
    }
  } catch (const cv::Exception&) {
    m.release();
  }
  if (m.empty()) fail(key, expected + ", got " + describeNode(n));
  if (m.channels() != 1) fail(key, expected + " of one channel");
  m.convertTo(m, CV_64F);
  if ((rows > 0 && m.rows != rows) || (cols > 0 && m.cols != cols))
    fail(key, expected + ", got " + shapeText(m));
  if (!cv::checkRange(m)) fail(key, "contains a value that is not a finite number");
  return m;
}

std::vector<double> StorageReader::vector(const std::string& key, int min_size,
                                          int max_size) const {
  const cv::Mat m = matrix(key, -1, -1);
  if (m.rows != 1 && m.cols != 1)
    fail(key, "expected a 1xN vector, got " + shapeText(m));
  const int n = static_cast<int>(m.total());
  if (n < min_size || n > max_size)
    fail(key, "expected " + std::to_string(min_size) + ".." + std::to_string(max_size) +
                  " values, got " + std::to_string(n));
  return std::vector<double>(m.begin<double>(), m.end<double>());
}

double StorageReader::number(const cv::FileNode& n, const std::string& key, double min,
                             double max) const {
  if (n.isNone()) fail(key, "missing; expected a number");
  if (!n.isInt() && !n.isReal()) fail(key, "expected a number, got " + describeNode(n));
  const double v = n.real();
  if (!std::isfinite(v) || v < min || v > max) {
    std::ostringstream s;
    s << "expected a number in [" << min << ", " << max << "], got " << v;
    fail(key, s.str());
  }
  return v;
}

double StorageReader::number(const std::string& key, double min, double max) const {
  return number(node(key), key, min, max);
}

int StorageReader::integer(const std::string& key, int min, int max) const {
  const double v = number(key, min, max);
  if (v != std::floor(v)) fail(key, "expected a whole number, got " + std::to_string(v));
  return static_cast<int>(v);
}

std::optional<double> StorageReader::optionalNumber(const std::string& key, double min,
                                                    double max) const {
  if (!has(key)) return std::nullopt;
  return number(key, min, max);
}

std::string StorageReader::text(const cv::FileNode& n, const std::string& key) const {
  if (n.isNone()) fail(key, "missing; expected a text value");
  if (!n.isString()) fail(key, "expected a text value, got " + describeNode(n));
  return n.string();
}

std::string StorageReader::text(const std::string& key) const { return text(node(key), key); }

cv::FileStorage openStorageForWriting(const std::filesystem::path& path) {
  cv::FileStorage fs;
  try {
    const bool xml = path.extension() == ".xml";
    fs.open(path.string(), cv::FileStorage::WRITE |
                               (xml ? cv::FileStorage::FORMAT_XML : cv::FileStorage::FORMAT_YAML));
  } catch (const cv::Exception& e) {
    throw Error(path.string() + ": cannot write the file (" + e.err + ")");
  }
  if (!fs.isOpened()) throw Error(path.string() + ": cannot write the file");
  return fs;
}

}  // namespace lapar
