#include "tracking/tools/trained_detector.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include <opencv2/ml.hpp>
#include <ostream>
#include <random>

#include <opencv2/imgproc.hpp>

#include "media/error.h"
#include "tracking/anchor/frame_pyramid.h"
#include "tracking/storage_file.h"

namespace lapar {
namespace {

constexpr int kMaxHitsPerFrame = 400;
constexpr double kWeakDeviations = 3.0;
// Detection windows every half cell; a window's 16 px blocks then lie on the same 4 px lattice
// for every window, so one lattice of block descriptors serves all windows and every part
// (HOGDescriptor::detect computes it again for each part: two thirds of its time).
constexpr int kWindowStridePx = 4;
constexpr int kBlockPx = 16, kBlockStridePx = 8, kBlockFloats = 36;  // makeHog's layout

cv::HOGDescriptor makeHog(int window) {
  return cv::HOGDescriptor(cv::Size(window, window), cv::Size(kBlockPx, kBlockPx),
                           cv::Size(kBlockStridePx, kBlockStridePx), cv::Size(8, 8), 9);
}

// The frame as grey at the model's working width; returns the scale applied.
double workingGrey(const cv::Mat& bgr, int work_width, cv::Mat& grey, cv::Mat& scratch) {
  const double scale = static_cast<double>(work_width) / bgr.cols;
  const cv::Mat g = greyImage(bgr);
  if (std::abs(scale - 1) < 1e-9) {
    grey = g;
    return 1.0;
  }
  cv::resize(g, scratch, cv::Size(), scale, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  grey = scratch;
  return scale;
}

// A window-sized patch centred on centre_px, rotated by angle and scaled (1 = as is).
cv::Mat extractPatch(const cv::Mat& grey, const cv::Point2d& centre_px, int window,
                     double angle_rad, double scale) {
  const double c = (window - 1) / 2.0;
  const double ca = std::cos(angle_rad) / scale, sa = std::sin(angle_rad) / scale;
  // Patch pixel q maps to image pixel R * (q - c) / scale + centre.
  const cv::Matx23d m(ca, -sa, centre_px.x - ca * c + sa * c, sa, ca,
                      centre_px.y - sa * c - ca * c);
  cv::Mat patch;
  cv::warpAffine(grey, patch, m, cv::Size(window, window), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REFLECT_101);
  return patch;
}

std::vector<float> describe(const cv::HOGDescriptor& hog, const cv::Mat& patch) {
  std::vector<float> d;
  hog.compute(patch, d);
  return d;
}

double rawScore(const TipModelPart& part, const std::vector<float>& d) {
  double s = part.linear.back();
  for (size_t i = 0; i < d.size(); ++i) s += part.linear[i] * d[i];
  return s;
}

bool farFromTips(const cv::Point2d& p, const std::vector<cv::Point2d>& tips, double distance) {
  for (const auto& t : tips)
    if (cv::norm(p - t) < distance) return false;
  return true;
}

struct Samples {
  cv::Mat features;  // CV_32F, one row per sample
  void add(const std::vector<float>& d) { features.push_back(cv::Mat(d).reshape(1, 1)); }
  int size() const { return features.rows; }
};

struct WorkingSet {
  std::vector<cv::Mat> grey;
  std::vector<std::vector<cv::Point2d>> tips;                   // every tool's
  std::vector<std::vector<std::pair<std::string, cv::Point2d>>> labelled;
};

WorkingSet toWorkingSet(const TipTrainingSet& set, int work_width) {
  WorkingSet w;
  for (size_t i = 0; i < set.frames.size(); ++i) {
    cv::Mat grey, scratch;
    const double s = workingGrey(set.frames[i], work_width, grey, scratch);
    w.grey.push_back(grey.clone());
    std::vector<cv::Point2d> tips;
    std::vector<std::pair<std::string, cv::Point2d>> labelled;
    for (const TipLabel& t : set.tips[i]) {
      tips.push_back((t.tip_px + cv::Point2d(0.5, 0.5)) * s - cv::Point2d(0.5, 0.5));
      labelled.emplace_back(t.tool, tips.back());
    }
    w.tips.push_back(tips);
    w.labelled.push_back(labelled);
  }
  return w;
}

void addPositives(const WorkingSet& w, const std::string& tool, const TipModelParams& p,
                  const cv::HOGDescriptor& hog, std::mt19937_64& rng, Samples& samples) {
  std::uniform_real_distribution<double> unit(-1, 1);
  for (size_t f = 0; f < w.grey.size(); ++f) {
    for (const auto& [label, tip] : w.labelled[f]) {
      if (label != tool) continue;
      for (int k = 0; k < p.positives_per_tip; ++k) {
        // The first copy is the labelled window itself.
        const double jx = k ? p.jitter_px * unit(rng) : 0, jy = k ? p.jitter_px * unit(rng) : 0;
        const double angle = k ? p.rotate_deg * std::numbers::pi / 180 * unit(rng) : 0;
        const double scale = k ? 1 + p.rescale * unit(rng) : 1;
        const cv::Point2d c = tip + cv::Point2d(jx, jy);
        samples.add(describe(hog, extractPatch(w.grey[f], c, p.window_px, angle, scale)));
      }
    }
  }
}

void addRandomNegatives(const WorkingSet& w, const TipModelParams& p, const cv::HOGDescriptor& hog,
                        std::mt19937_64& rng, Samples& samples) {
  const double min_distance = p.negative_distance * p.window_px;
  for (size_t f = 0; f < w.grey.size(); ++f) {
    std::uniform_real_distribution<double> x(0, w.grey[f].cols - 1), y(0, w.grey[f].rows - 1);
    int added = 0;
    for (int attempt = 0; added < p.negatives_per_frame && attempt < 50 * p.negatives_per_frame;
         ++attempt) {
      const cv::Point2d c(x(rng), y(rng));
      if (!farFromTips(c, w.tips[f], min_distance)) continue;
      samples.add(describe(hog, extractPatch(w.grey[f], c, p.window_px, 0, 1)));
      ++added;
    }
  }
}

// A linear SVM of positives against negatives, oriented so tips score high, with its
// threshold: the 3rd percentile of the training positives' scores, or the 99th of the
// negatives' when that is higher (a frame has thousands of windows: a threshold inside the
// negatives floods it with hits).
void fitPart(TipModelPart& part, const Samples& pos, const Samples& neg, double c) {
  cv::Mat features, responses;
  cv::vconcat(pos.features, neg.features, features);
  responses = cv::Mat(pos.size() + neg.size(), 1, CV_32S, cv::Scalar(-1));
  responses.rowRange(0, pos.size()).setTo(1);
  auto svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(cv::ml::SVM::LINEAR);
  svm->setC(c);
  svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS,
                                        20000, 1e-4));
  svm->train(cv::ml::TrainData::create(features, cv::ml::ROW_SAMPLE, responses));
  const cv::Mat sv = svm->getSupportVectors();  // one compressed vector for a linear SVM
  cv::Mat alpha, index;
  const double rho = svm->getDecisionFunction(0, alpha, index);
  part.linear.assign(sv.ptr<float>(0), sv.ptr<float>(0) + sv.cols);
  part.linear.push_back(static_cast<float>(-rho));
  part.positives = pos.size();
  auto scores = [&](const Samples& s) {
    std::vector<double> out;
    for (int i = 0; i < s.size(); ++i) {
      const float* row = s.features.ptr<float>(i);
      out.push_back(rawScore(part, std::vector<float>(row, row + s.features.cols)));
    }
    return out;
  };
  std::vector<double> p = scores(pos), n = scores(neg);
  const double mean_p = std::accumulate(p.begin(), p.end(), 0.0) / p.size();
  const double mean_n = std::accumulate(n.begin(), n.end(), 0.0) / n.size();
  if (mean_p < mean_n) {  // the SVM's sign convention depends on the label order
    for (float& w : part.linear) w = -w;
    for (double& v : p) v = -v;
    for (double& v : n) v = -v;
  }
  std::sort(p.begin(), p.end());
  std::sort(n.begin(), n.end());
  part.threshold = std::max(p[p.size() * 3 / 100], n[n.size() * 99 / 100]);
  part.typical = std::max(p[p.size() / 2], part.threshold);
  double var = 0;
  const double m = std::accumulate(p.begin(), p.end(), 0.0) / p.size();
  for (double v : p) var += (v - m) * (v - m);
  part.score_scale = std::max(1e-3, std::sqrt(var / p.size()));
  // Inside a track's gate a window down to 3 standard deviations below the training tips'
  // median still counts (chosen a priori: below that a window is unlike any training tip).
  part.weak_threshold = std::min(part.threshold, part.typical - kWeakDeviations * part.score_scale);
}

int addHardNegatives(const TipModel& model, const WorkingSet& w, Samples& negatives) {
  TrainedTipDetector detector(model);
  const TipModelParams& p = model.params;
  int added = 0;
  for (size_t f = 0; f < w.grey.size(); ++f) {
    cv::Mat bgr;
    cv::cvtColor(w.grey[f], bgr, cv::COLOR_GRAY2BGR);
    for (const ToolCandidate& c : detector.detect(bgr)) {
      if (!farFromTips(c.tip_px, w.tips[f], p.negative_distance * p.window_px)) continue;
      negatives.add(describe(model.hog, extractPatch(w.grey[f], c.tip_px, p.window_px, 0, 1)));
      ++added;
    }
  }
  return added;
}

}  // namespace

TipModel trainTipModel(const TipTrainingSet& set, const TipModelParams& params,
                       std::ostream* log) {
  if (params.window_px < 16 || params.window_px % 8)
    throw UsageError("the detector window must be a multiple of 8 pixels, at least 16; got " +
                     std::to_string(params.window_px));
  std::vector<std::string> tools;
  for (const auto& frame : set.tips)
    for (const TipLabel& t : frame)
      if (std::find(tools.begin(), tools.end(), t.tool) == tools.end()) tools.push_back(t.tool);
  if (tools.empty()) throw Error("no labelled tips to train on");
  TipModel model;
  model.params = params;
  model.hog = makeHog(params.window_px);
  std::mt19937_64 rng(params.seed);
  const WorkingSet w = toWorkingSet(set, params.work_width_px);
  std::vector<Samples> positives(tools.size());
  for (size_t i = 0; i < tools.size(); ++i)
    addPositives(w, tools[i], params, model.hog, rng, positives[i]);
  Samples negatives;
  addRandomNegatives(w, params, model.hog, rng, negatives);
  auto fitAll = [&] {
    model.parts.assign(tools.size(), {});
    for (size_t i = 0; i < tools.size(); ++i) {
      model.parts[i].tool = tools[i];
      fitPart(model.parts[i], positives[i], negatives, params.svm_c);
    }
  };
  if (log) {
    *log << "training on " << set.frames.size() << " frames, " << negatives.size()
         << " negatives;";
    for (size_t i = 0; i < tools.size(); ++i)
      *log << " " << tools[i] << ": " << positives[i].size() << " positives";
    *log << "\n";
  }
  fitAll();
  for (int round = 0; round < params.hard_negative_rounds; ++round) {
    const int added = addHardNegatives(model, w, negatives);
    if (log) *log << "hard-negative round " << round + 1 << ": " << added << " added\n";
    if (added == 0) break;
    fitAll();
  }
  model.negatives = negatives.size();
  return model;
}

double tipWindowScore(const TipModel& model, size_t part, const cv::Mat& grey,
                      const cv::Point2d& centre_px) {
  return rawScore(model.parts.at(part),
                  describe(model.hog, extractPatch(grey, centre_px, model.params.window_px, 0, 1)));
}

void saveTipModel(const std::filesystem::path& path, const TipModel& model) {
  const TipModelParams& p = model.params;
  cv::FileStorage fs = openStorageForWriting(path);
  fs << "detector" << "trained" << "features" << "hog" << "classifier" << "svm";
  fs << "window_px" << p.window_px << "work_width_px" << p.work_width_px;
  fs << "scales" << p.scales << "negatives" << model.negatives;
  fs << "provenance" << model.provenance;
  fs << "parts" << "[";
  for (const TipModelPart& part : model.parts) {
    fs << "{" << "tool" << part.tool << "threshold" << part.threshold;
    fs << "weak_threshold" << part.weak_threshold << "typical" << part.typical;
    fs << "score_scale" << part.score_scale << "positives" << part.positives;
    fs << "linear" << cv::Mat(part.linear).reshape(1, 1) << "}";
  }
  fs << "]";
  fs.release();
}

namespace {

TipModelPart readPart(const StorageReader& in, const cv::FileNode& n, size_t index,
                      size_t descriptor_size) {
  const std::string where = "parts: item " + std::to_string(index + 1) + ": ";
  if (!n.isMap()) in.fail("parts", where + "expected a map {tool, threshold, linear, ...}");
  TipModelPart part;
  part.tool = in.text(n["tool"], "tool");
  part.threshold = in.number(n["threshold"], "threshold", -1e6, 1e6);
  part.weak_threshold = n["weak_threshold"].isNone()
                            ? part.threshold
                            : in.number(n["weak_threshold"], "weak_threshold", -1e6, part.threshold);
  part.typical = in.number(n["typical"], "typical", -1e6, 1e6);
  part.score_scale = in.number(n["score_scale"], "score_scale", 1e-6, 1e6);
  if (!n["positives"].isNone())
    part.positives = static_cast<int>(in.number(n["positives"], "positives", 0, 1 << 30));
  cv::Mat w;
  try {
    if (n["linear"].isSeq()) {
      std::vector<float> v;
      n["linear"] >> v;
      w = cv::Mat(v, true);
    } else {
      n["linear"] >> w;
    }
  } catch (const cv::Exception&) {
    w.release();
  }
  if (w.empty() || w.channels() != 1 || (w.rows != 1 && w.cols != 1))
    in.fail("linear", where + "expected a 1xN matrix of SVM weights");
  w.convertTo(w, CV_32F);
  if (w.total() != descriptor_size + 1)
    in.fail("linear", where + "expected " + std::to_string(descriptor_size + 1) +
                          " weights for the window size, got " + std::to_string(w.total()));
  part.linear.assign(w.begin<float>(), w.end<float>());
  return part;
}

}  // namespace

TipModel loadTipModel(const std::filesystem::path& path) {
  StorageReader in(path, "a trained tip detector (`lapar train-detector`)");
  if (in.text("detector") != "trained")
    in.fail("detector", "expected \"trained\", got \"" + in.text("detector") + "\"");
  if (in.text("features") != "hog")
    in.fail("features", "expected \"hog\", got \"" + in.text("features") + "\"");
  if (in.text("classifier") != "svm")
    in.fail("classifier", "expected \"svm\", got \"" + in.text("classifier") + "\"");
  TipModel model;
  TipModelParams& p = model.params;
  p.window_px = in.integer("window_px", 16, 512);
  if (p.window_px % 8) in.fail("window_px", "expected a multiple of 8");
  p.work_width_px = in.integer("work_width_px", 16, 8192);
  p.scales = in.vector("scales", 1, 16);
  for (double s : p.scales)
    if (!(s > 0.1 && s < 10)) in.fail("scales", "expected scales in (0.1, 10)");
  if (in.has("negatives")) model.negatives = in.integer("negatives", 0, 1 << 30);
  if (in.has("provenance")) model.provenance = in.text("provenance");
  model.hog = makeHog(p.window_px);
  const cv::FileNode parts = in.node("parts");
  if (!parts.isSeq() || parts.size() == 0)
    in.fail("parts", "expected a list of per-instrument classifiers");
  for (size_t i = 0; i < parts.size(); ++i)
    model.parts.push_back(readPart(in, parts[static_cast<int>(i)], i,
                                   model.hog.getDescriptorSize()));
  return model;
}

TrainedTipDetector::TrainedTipDetector(TipModel model)
    : model_(std::move(model)), block_hog_(makeHogBlockDescriptor()) {
  if (model_.parts.empty()) throw Error("trained tip detector: the model has no classifier");
}

std::vector<std::string> TrainedTipDetector::tools() const {
  std::vector<std::string> out;
  for (const TipModelPart& part : model_.parts) out.push_back(part.tool);
  return out;
}

cv::HOGDescriptor makeHogBlockDescriptor() { return makeHog(kBlockPx); }

void computeHogBlocks(const cv::HOGDescriptor& block_hog, const cv::Mat& grey, int window_px,
                      HogBlockLattice& lattice) {
  lattice.padding = window_px / 2 / 8 * 8;
  lattice.cols = (grey.cols + 2 * lattice.padding - kBlockPx) / kWindowStridePx + 1;
  lattice.rows = (grey.rows + 2 * lattice.padding - kBlockPx) / kWindowStridePx + 1;
  block_hog.compute(grey, lattice.blocks, cv::Size(kWindowStridePx, kWindowStridePx),
                    cv::Size(lattice.padding, lattice.padding));
  const size_t points = static_cast<size_t>(lattice.cols) * lattice.rows;
  CV_Assert(lattice.blocks.size() == points * kBlockFloats);
  lattice.planes.resize(lattice.blocks.size());
  for (size_t p = 0; p < points; ++p)
    for (int k = 0; k < kBlockFloats; ++k)
      lattice.planes[k * points + p] = lattice.blocks[p * kBlockFloats + k];
}

// Each window's score is a sum over its blocks' features: accumulated a row of windows at a
// time, feature plane by feature plane, so that the inner loop runs along contiguous windows.
void scoreHogWindows(const HogBlockLattice& lattice, const std::vector<float>& linear,
                     int window_px, double threshold, std::vector<cv::Point>& found,
                     std::vector<double>& weights) {
  constexpr int kStep = kBlockStridePx / kWindowStridePx;  // lattice points between blocks
  const int blocks = (window_px - kBlockPx) / kBlockStridePx + 1;
  CV_Assert(linear.size() == static_cast<size_t>(blocks * blocks * kBlockFloats + 1));
  const int nx = lattice.cols - (blocks - 1) * kStep, ny = lattice.rows - (blocks - 1) * kStep;
  if (nx <= 0 || ny <= 0) return;
  const size_t plane = static_cast<size_t>(lattice.cols) * lattice.rows;
  std::vector<float> sum(nx);
  for (int y = 0; y < ny; ++y) {
    std::fill(sum.begin(), sum.end(), linear.back());
    // A window's blocks run down each column first (HOGDescriptor's order).
    for (int j = 0; j < blocks; ++j)
      for (int i = 0; i < blocks; ++i) {
        const float* w = linear.data() + (j * blocks + i) * kBlockFloats;
        const float* at = lattice.planes.data() + (y + kStep * i) * lattice.cols + kStep * j;
        for (int k = 0; k < kBlockFloats; ++k) {
          const float wk = w[k];
          const float* p = at + k * plane;
          for (int x = 0; x < nx; ++x) sum[x] += wk * p[x];
        }
      }
    for (int x = 0; x < nx; ++x)
      if (sum[x] >= threshold) {
        found.emplace_back(x * kWindowStridePx - lattice.padding,
                           y * kWindowStridePx - lattice.padding);
        weights.push_back(sum[x]);
      }
  }
}

void TrainedTipDetector::collectHits(size_t part, const HogBlockLattice& lattice,
                                     const cv::Rect& roi, double scale, double threshold,
                                     std::vector<Hit>& hits) const {
  const int window = model_.params.window_px;
  const double c = (window - 1) / 2.0;
  std::vector<cv::Point> found;
  std::vector<double> weights;
  scoreHogWindows(lattice, model_.parts[part].linear, window, threshold, found, weights);
  for (size_t i = 0; i < found.size(); ++i)
    hits.push_back({cv::Point2d((found[i].x + c + 0.5) / scale - 0.5 + roi.x,
                                (found[i].y + c + 0.5) / scale - 0.5 + roi.y),
                    weights[i], window / scale});
}

// Groups hits around the strongest ones; each group's tip is its score-weighted centre.
void TrainedTipDetector::groupHits(size_t part, std::vector<Hit>& hits, double threshold,
                                   double frame_scale, std::vector<ToolCandidate>& out) const {
  const TipModelPart& m = model_.parts[part];
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.raw > b.raw; });
  if (hits.size() > kMaxHitsPerFrame) hits.resize(kMaxHitsPerFrame);
  std::vector<char> used(hits.size(), 0);
  for (size_t i = 0; i < hits.size(); ++i) {
    if (used[i]) continue;
    const Hit& seed = hits[i];
    cv::Point2d sum;
    double total = 0;
    for (size_t j = i; j < hits.size(); ++j) {
      if (used[j]) continue;
      const double d = cv::norm(hits[j].centre - seed.centre);
      if (d > 0.5 * seed.window) continue;
      used[j] = 1;
      if (d > 0.25 * seed.window) continue;
      const double weight = hits[j].raw - threshold + 1e-3 * m.score_scale;
      sum += hits[j].centre * weight;
      total += weight;
    }
    ToolCandidate c;
    const cv::Point2d centre = sum * (1.0 / total);
    c.tip_px = (centre + cv::Point2d(0.5, 0.5)) * (1.0 / frame_scale) - cv::Point2d(0.5, 0.5);
    const double half = seed.window / frame_scale / 2;
    c.box_px = cv::Rect2d(c.tip_px.x - half, c.tip_px.y - half, 2 * half, 2 * half);
    c.score = 1.0 / (1.0 + std::exp(-(seed.raw - m.typical) / m.score_scale));
    c.label = m.tool;
    out.push_back(c);
  }
}

std::vector<ToolCandidate> TrainedTipDetector::detect(const cv::Mat& bgr,
                                                      const cv::Rect& search_px) {
  return search(bgr, search_px, "", false);
}

std::vector<ToolCandidate> TrainedTipDetector::redetect(const cv::Mat& bgr,
                                                        const cv::Rect& search_px,
                                                        const std::string& tool) {
  return search(bgr, search_px, tool, true);
}

// Every part (or only `tool`'s) at its threshold, or at its weak threshold.
std::vector<ToolCandidate> TrainedTipDetector::search(const cv::Mat& bgr, const cv::Rect& search_px,
                                                      const std::string& tool, bool weak) {
  cv::Mat grey;
  const double s = workingGrey(bgr, model_.params.work_width_px, grey, grey_);
  cv::Rect roi(0, 0, grey.cols, grey.rows);
  if (search_px.area() > 0) {
    const int m = model_.params.window_px;
    roi &= cv::Rect(cvFloor(search_px.x * s) - m, cvFloor(search_px.y * s) - m,
                    cvCeil(search_px.width * s) + 2 * m, cvCeil(search_px.height * s) + 2 * m);
  }
  const std::vector<double>& scales = model_.params.scales;
  bool blocks_made = false;  // only once a part is searched (a second look may search none)
  const auto makeBlocks = [&] {
    lattices_.resize(scales.size());
    for (size_t k = 0; k < scales.size(); ++k) {
      cv::Mat image = grey(roi);
      if (std::abs(scales[k] - 1) > 1e-9) {
        cv::resize(image, scaled_, cv::Size(), scales[k], scales[k], cv::INTER_LINEAR);
        image = scaled_;
      }
      lattices_[k].blocks.clear();
      if (image.cols >= 8 && image.rows >= 8)
        computeHogBlocks(block_hog_, image, model_.params.window_px, lattices_[k]);
    }
    blocks_made = true;
  };
  std::vector<ToolCandidate> out;
  for (size_t part = 0; part < model_.parts.size(); ++part) {
    const TipModelPart& m = model_.parts[part];
    if (!tool.empty() && m.tool != tool) continue;
    if (weak && m.weak_threshold >= m.threshold) continue;  // nothing below detect()'s bar
    if (!blocks_made) makeBlocks();
    const double threshold = weak ? m.weak_threshold : m.threshold;
    std::vector<Hit> hits;
    for (size_t k = 0; k < scales.size(); ++k)
      if (!lattices_[k].blocks.empty())
        collectHits(part, lattices_[k], roi, scales[k], threshold, hits);
    groupHits(part, hits, threshold, s, out);
  }
  std::sort(out.begin(), out.end(),
            [](const ToolCandidate& a, const ToolCandidate& b) { return a.score > b.score; });
  return out;
}

CascadeTipDetector::CascadeTipDetector(const std::filesystem::path& xml) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(xml, ec))
    throw Error(xml.string() + ": cannot open the cascade: no such file");
  bool loaded = false;
  try {
    loaded = cascade_.load(xml.string());
  } catch (const cv::Exception& e) {
    throw Error(xml.string() + ": not an OpenCV cascade classifier (" + e.err + ")");
  }
  if (!loaded || cascade_.empty())
    throw Error(xml.string() +
                ": not an OpenCV cascade classifier (expected <opencv_storage><cascade> with "
                "stages, as opencv_traincascade writes)");
}

std::vector<ToolCandidate> CascadeTipDetector::detect(const cv::Mat& bgr,
                                                      const cv::Rect& search_px) {
  cv::Rect roi(0, 0, bgr.cols, bgr.rows);
  if (search_px.area() > 0) roi &= search_px;
  const cv::Mat g = greyImage(bgr(roi));
  cv::equalizeHist(g, grey_);
  // Neighbour counts as the score: outputRejectLevels would return every window of a short
  // cascade, rejected or not.
  std::vector<cv::Rect> boxes;
  std::vector<int> neighbours;
  cascade_.detectMultiScale(grey_, boxes, neighbours, 1.1, 3);
  std::vector<ToolCandidate> out;
  for (size_t i = 0; i < boxes.size(); ++i) {
    ToolCandidate c;
    const cv::Rect2d b(boxes[i].x + roi.x, boxes[i].y + roi.y, boxes[i].width, boxes[i].height);
    c.box_px = b;
    c.tip_px = cv::Point2d(b.x + b.width / 2 - 0.5, b.y + b.height / 2 - 0.5);
    c.score = i < neighbours.size() ? 1.0 - std::exp(-neighbours[i] / 6.0) : 0.5;
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(),
            [](const ToolCandidate& a, const ToolCandidate& b) { return a.score > b.score; });
  return out;
}

}  // namespace lapar
