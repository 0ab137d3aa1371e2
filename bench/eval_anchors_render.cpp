#include "bench/eval_anchors_render.h"

#include <array>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench/eval_anchors_metrics.h"
#include "media/error.h"
#include "media/ffmpeg/video_reader.h"
#include "media/ffmpeg/video_writer.h"
#include "media/geometry.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;

// One colour per anchor, none of them a tissue, glare or instrument colour (BGR).
const std::array<cv::Vec3b, 4> kRingColours = {
    cv::Vec3b(0, 255, 0), cv::Vec3b(255, 0, 0), cv::Vec3b(255, 255, 0), cv::Vec3b(255, 0, 255)};
constexpr int kColourTolerance = 70;  // per channel, after the encoder's chroma subsampling

std::string hex(const cv::Vec3b& bgr) {
  char b[8];
  std::snprintf(b, sizeof(b), "#%02X%02X%02X", bgr[2], bgr[1], bgr[0]);
  return b;
}

double radiusOf(const AnchorSpec& a) { return cv::norm(a.region.outline.front() - a.region.point); }

void writeLesson(const EvalSequence& seq, const RenderMeasureOptions& o, const fs::path& dir) {
  fs::create_directories(dir);
  if (!cv::imwrite((dir / "reference.png").string(), seq.reference()))
    throw Error((dir / "reference.png").string() + ": cannot write");
  nlohmann::json anchors = nlohmann::json::array(), rings = nlohmann::json::array();
  for (size_t i = 0; i < seq.anchors().size(); ++i) {
    const AnchorSpec& a = seq.anchors()[i];
    const nlohmann::json point = {a.region.point.x, a.region.point.y};
    anchors.push_back({{"id", a.id}, {"point", point}, {"radius", radiusOf(a)},
                       {"model", toString(a.model)}});
    rings.push_back({{"id", "ring_" + a.id}, {"type", "outline"}, {"anchor", a.id},
                     {"shape", "circle"}, {"center", point}, {"radius_px", o.ring_radius_px},
                     {"color", hex(kRingColours[i % kRingColours.size()])},
                     {"width_px", o.ring_width_px}});
  }
  const nlohmann::json lesson = {
      {"lapar_lesson", 1},
      {"title", "Pins on the anchors"},
      {"reference_image", "reference.png"},
      {"anchors", anchors},
      {"steps", {{{"id", "pins"}, {"title", "Pins"}, {"overlays", rings},
                  {"advance", {{"type", "time"}, {"after_s", 3600}}}}}}};
  std::ofstream(dir / "lesson.json") << lesson.dump(2) << '\n';
  std::ofstream(dir.parent_path() / "anchors.json")
      << nlohmann::json{{"reference_frame", 0}, {"anchors", anchors}}.dump(2) << '\n';
}

// Writes the sequence as a video; returns each frame's truth.
std::vector<std::vector<AnchorTruth>> writeVideo(EvalSequence& seq, const RenderMeasureOptions& o,
                                                 const fs::path& path) {
  std::vector<std::vector<AnchorTruth>> truth;
  std::unique_ptr<VideoWriter> writer;
  while (auto f = seq.next()) {
    if (!writer) {
      WriterOptions w;
      w.width = f->frame.image.cols;
      w.height = f->frame.image.rows;
      w.frame_rate = Rational{static_cast<int>(std::lround(seq.fps())), 1};
      w.crf = o.input_crf;
      w.preset = "fast";
      writer = VideoWriter::open(path, w);
    }
    writer->write(f->frame);
    truth.push_back(f->truth);
  }
  if (writer) writer->close();
  return truth;
}

struct RingSighting {
  int64_t pixels = 0;
  cv::Point2d centroid;
};

RingSighting sight(const cv::Mat& mask) {
  const cv::Moments m = cv::moments(mask, true);
  RingSighting s;
  s.pixels = static_cast<int64_t>(m.m00);
  if (m.m00 > 0) s.centroid = {m.m10 / m.m00, m.m01 / m.m00};
  return s;
}

// The ring as it should be drawn: the lesson's circle (reference pixels, with its width) carried
// by the anchor's true homography, clipped to the picture.
RingSighting idealRing(cv::Size size, const cv::Matx33d& h, const cv::Point2d& centre,
                       const RenderMeasureOptions& o) {
  auto contour = [&](double radius) {
    std::vector<cv::Point> out;
    for (int k = 0; k < 64; ++k) {
      const double a = 2 * CV_PI * k / 64;
      const cv::Point2d p = applyHomography(h, centre + radius * cv::Point2d(std::cos(a), std::sin(a)));
      out.emplace_back(cvRound(p.x * 16), cvRound(p.y * 16));
    }
    return std::vector<std::vector<cv::Point>>{out};
  };
  cv::Mat mask(size, CV_8U, cv::Scalar(0));
  constexpr int kShift = 4;
  cv::fillPoly(mask, contour(o.ring_radius_px + o.ring_width_px / 2.0), cv::Scalar(255),
               cv::LINE_8, kShift);
  cv::fillPoly(mask, contour(o.ring_radius_px - o.ring_width_px / 2.0), cv::Scalar(0), cv::LINE_8,
               kShift);
  return sight(mask);
}

RingSighting colourSighting(const cv::Mat& bgr, const cv::Vec3b& colour) {
  cv::Scalar lo, hi;
  for (int c = 0; c < 3; ++c) {
    lo[c] = std::max(0, colour[c] - kColourTolerance);
    hi[c] = std::min(255, colour[c] + kColourTolerance);
  }
  cv::Mat mask;
  cv::inRange(bgr, lo, hi, mask);
  return sight(mask);
}

void scoreFrame(const cv::Mat& bgr, const std::vector<AnchorTruth>& truth,
                const EvalSequence& seq, const RenderMeasureOptions& o, RenderScore& score) {
  for (size_t i = 0; i < truth.size() && i < seq.anchors().size(); ++i) {
    if (!truth[i].centre_inside) continue;
    ++score.counted;
    const RingSighting ideal = idealRing(bgr.size(), truth[i].h, seq.anchors()[i].region.point, o);
    const RingSighting seen = colourSighting(bgr, kRingColours[i % kRingColours.size()]);
    const bool shown = ideal.pixels > 0 && seen.pixels >= o.min_ring_fraction * ideal.pixels;
    const double error = cv::norm(seen.centroid - ideal.centroid);
    const bool right = shown && error <= kSuccessPx;
    score.right += right;
    score.wrong += shown && !right;
    if (o.log_failures && !right)
      std::fprintf(stderr, "render failure %s frame %lld %s %s: %lld of %lld ring pixels, %.1f px off\n",
                   seq.name().c_str(), static_cast<long long>(score.frames),
                   seq.anchors()[i].id.c_str(), shown ? "wrong" : "hidden",
                   static_cast<long long>(seen.pixels), static_cast<long long>(ideal.pixels),
                   shown ? error : -1.0);
  }
}

std::string shellQuoted(const fs::path& p) { return "'" + p.string() + "'"; }

void runLapar(const RenderMeasureOptions& o, const std::string& arguments, const fs::path& log,
              const EvalSequence& seq) {
  const std::string command = shellQuoted(o.lapar) + " " + arguments + " > " + shellQuoted(log) +
                              " 2>&1";
  if (std::system(command.c_str()) != 0)
    throw Error("lapar failed on " + seq.name() + " (see " + log.string() + ")");
}

// tracks.csv rows (frame,t_s,anchor,status,confidence,x_px,y_px) scored against the truth.
void scoreTracks(const fs::path& csv, const std::vector<std::vector<AnchorTruth>>& truth,
                 const EvalSequence& seq, RenderScore& score) {
  std::ifstream in(csv);
  std::string line;
  if (!std::getline(in, line)) throw Error(csv.string() + ": empty");
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) f.push_back(cell);
    if (f.size() < 5) throw Error(csv.string() + ": bad row " + line);
    const size_t frame = std::stoul(f[0]);
    size_t i = 0;
    while (i < seq.anchors().size() && seq.anchors()[i].id != f[2]) ++i;
    if (frame >= truth.size() || i == seq.anchors().size())
      throw Error(csv.string() + ": row for an unknown frame or anchor: " + line);
    if (!truth[frame][i].centre_inside || f[3] == "acquiring" || f[3] == "lost") continue;
    if (f.size() < 7) throw Error(csv.string() + ": tracking row without a position: " + line);
    const cv::Point2d at(std::stod(f[5]), std::stod(f[6]));
    const cv::Point2d place = applyHomography(truth[frame][i].h, seq.anchors()[i].region.point);
    (cv::norm(at - place) <= kSuccessPx ? score.track_right : score.track_wrong)++;
  }
}

}  // namespace

void RenderScore::merge(const RenderScore& o) {
  counted += o.counted;
  right += o.right;
  wrong += o.wrong;
  frames += o.frames;
  render_s += o.render_s;
  track_right += o.track_right;
  track_wrong += o.track_wrong;
}

RenderScore measureLessonRender(EvalSequence& seq, const RenderMeasureOptions& o) {
  std::string name = seq.name();
  std::replace(name.begin(), name.end(), '/', '_');
  const fs::path dir = fs::path(o.work_dir) / name;
  fs::create_directories(dir);
  writeLesson(seq, o, dir / "lesson");
  const auto truth = writeVideo(seq, o, dir / "input.mp4");
  const fs::path output = dir / "rendered.mkv";
  RenderScore score;
  const auto started = std::chrono::steady_clock::now();
  runLapar(o, "render --lesson " + shellQuoted(dir / "lesson") + " --input " +
                  shellQuoted(dir / "input.mp4") + " --output " + shellQuoted(output) +
                  " --codec ffv1", dir / "render.log", seq);
  score.render_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  runLapar(o, "track --input " + shellQuoted(dir / "input.mp4") + " --anchors " +
                  shellQuoted(dir / "anchors.json") + " --output " + shellQuoted(dir / "tracks.csv"),
           dir / "track.log", seq);
  scoreTracks(dir / "tracks.csv", truth, seq, score);
  auto reader = VideoReader::open(output);
  while (auto f = reader->read()) {
    if (score.frames >= static_cast<int64_t>(truth.size()))
      throw Error(output.string() + ": more frames than the input's " +
                  std::to_string(truth.size()));
    scoreFrame(f->image, truth[score.frames], seq, o, score);
    ++score.frames;
  }
  if (score.frames != static_cast<int64_t>(truth.size()))
    throw Error(output.string() + ": " + std::to_string(score.frames) + " frames, the input has " +
                std::to_string(truth.size()));
  return score;
}

}  // namespace lapar
