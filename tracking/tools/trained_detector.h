#pragma once
// Trained tip detectors (thesis ch. VI), and the training that `lapar train-detector` runs.
//
// TrainedTipDetector: sliding-window linear SVMs over HOG features, one per instrument in the
// labels (one linear template holds one appearance: a left and a right instrument look like
// mirror images), trained on labelled tips (positives: windows centred on each tip, with small
// shifts, rotations and scale changes; negatives: windows away from every tip, then hard
// negatives the first models still fire on), evaluated densely by cv::HOGDescriptor::detect.
// Frames are scaled to the width the model was trained at; hits are grouped and each group's
// tip is the score-weighted mean of its windows' centres; candidates carry the instrument's
// label from the training labels. redetect() looks again inside a tracker's gate down to each
// part's weak threshold (3 standard deviations of the training tips' scores below their median).
// The windows' HOG blocks are computed once per frame and scale, for all parts together.
//
// CascadeTipDetector: an existing OpenCV cascade (Haar or LBP XML from opencv_traincascade);
// the tip is the centre of each detected box, as in the thesis.
//
// Expected usage:
//   TipModel model = trainTipModel(training_set, TipModelParams{});
//   saveTipModel("model.yml", model);
//   TrainedTipDetector detector(loadTipModel("model.yml"));
//
// Neither keeps state between frames; cascade candidates have no label.

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include <opencv2/objdetect.hpp>

#include "tracking/tools/tip_labels.h"
#include "tracking/tools/tool_detector.h"

namespace lapar {

struct TipModelParams {
  int window_px = 64;             // square HOG window at the model's working width
  int work_width_px = 384;        // frames are scaled to this width (the training footage's)
  std::vector<double> scales{1.0};  // image scales searched at detection time
  int positives_per_tip = 6;      // augmented copies of each labelled tip
  double jitter_px = 2.0;         // positive shifts (working pixels)
  double rotate_deg = 8.0;        // positive rotations, up to +-
  double rescale = 0.25;          // positive scale changes, up to +- (zooms of the scope)
  int negatives_per_frame = 25;
  double negative_distance = 0.5;  // negatives at least this many windows from every tip
  int hard_negative_rounds = 2;
  double svm_c = 0.05;
  uint64_t seed = 1;
};

// Labelled frames to train on (BGR, any size; tips in that frame's pixels).
struct TipTrainingSet {
  std::vector<cv::Mat> frames;
  std::vector<std::vector<TipLabel>> tips;  // per frame, every visible tip with its tool
};

// One instrument's classifier.
struct TipModelPart {
  std::string tool;
  std::vector<float> linear;  // weights then bias (HOGDescriptor's layout)
  double threshold = 0;       // raw score above which a window is a hit
  double weak_threshold = 0;  // the lower bar of a re-search inside a track's gate
  double typical = 0;         // median raw score of the training tips: score 0.5
  double score_scale = 1;     // raw score -> 0..1 via a logistic with this scale
  int positives = 0;
};

struct TipModel {
  TipModelParams params;
  cv::HOGDescriptor hog;
  std::vector<TipModelPart> parts;
  int negatives = 0;
  std::string provenance;     // what it was trained on (written into the model file)
};

// Throws lapar::Error when the set has no tips. log: progress lines (may be null).
TipModel trainTipModel(const TipTrainingSet& set, const TipModelParams& params,
                       std::ostream* log = nullptr);
void saveTipModel(const std::filesystem::path& path, const TipModel& model);
TipModel loadTipModel(const std::filesystem::path& path);  // throws lapar::Error

// The sliding-window search's HOG blocks: a trained model's windows (every 4 px, over the image
// padded by half a window) have their 16 px blocks on one 4 px lattice, so the block
// descriptors are computed once for all windows and all parts (HOGDescriptor::detect computes
// them again for each part). Lattice point (x, y) lies at (x, y) * 4 - padding, row-major.
struct HogBlockLattice {
  std::vector<float> blocks;  // 36 per lattice point
  std::vector<float> planes;  // the same, feature by feature: 36 planes of cols x rows
  int cols = 0, rows = 0, padding = 0;
};
// block_hog: the model's block layout with a one-block window (made once by the caller).
cv::HOGDescriptor makeHogBlockDescriptor();
void computeHogBlocks(const cv::HOGDescriptor& block_hog, const cv::Mat& grey, int window_px,
                      HogBlockLattice& lattice);
// The windows whose linear SVM score (weights then bias, HOGDescriptor's layout) reaches
// threshold: their top-left corners (image pixels) and scores, as HOGDescriptor::detect with
// a 4 px window stride and half a window of padding gives them (to float rounding).
void scoreHogWindows(const HogBlockLattice& lattice, const std::vector<float>& linear,
                     int window_px, double threshold, std::vector<cv::Point>& found,
                     std::vector<double>& weights);

class TrainedTipDetector : public ToolDetector {
 public:
  explicit TrainedTipDetector(TipModel model);
  std::vector<ToolCandidate> detect(const cv::Mat& bgr, const cv::Rect& search_px = {}) override;
  std::vector<ToolCandidate> redetect(const cv::Mat& bgr, const cv::Rect& search_px,
                                      const std::string& tool) override;
  std::string name() const override { return "hog+svm"; }
  std::vector<std::string> tools() const override;
  const TipModel& model() const { return model_; }

 private:
  struct Hit {
    cv::Point2d centre;  // working pixels
    double raw;
    double window;       // working pixels
  };
  void collectHits(size_t part, const HogBlockLattice& lattice, const cv::Rect& roi, double scale,
                   double threshold, std::vector<Hit>& hits) const;
  void groupHits(size_t part, std::vector<Hit>& hits, double threshold, double frame_scale,
                 std::vector<ToolCandidate>& out) const;
  std::vector<ToolCandidate> search(const cv::Mat& bgr, const cv::Rect& search_px,
                                    const std::string& tool, bool weak);
  TipModel model_;
  cv::HOGDescriptor block_hog_;            // see computeHogBlocks
  std::vector<HogBlockLattice> lattices_;  // per image scale, this frame's
  cv::Mat grey_, scaled_;
};

class CascadeTipDetector : public ToolDetector {
 public:
  explicit CascadeTipDetector(const std::filesystem::path& xml);  // throws lapar::Error
  std::vector<ToolCandidate> detect(const cv::Mat& bgr, const cv::Rect& search_px = {}) override;
  std::string name() const override { return "cascade"; }

 private:
  cv::CascadeClassifier cascade_;
  cv::Mat grey_;
};

// Raw score of part `part` for the window centred at centre_px (working pixels) of a grey
// image at the model's working width.
double tipWindowScore(const TipModel& model, size_t part, const cv::Mat& grey,
                      const cv::Point2d& centre_px);

}  // namespace lapar
