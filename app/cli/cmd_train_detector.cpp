// `lapar train-detector`: trains the sliding-window tip detector (tracking/tools/trained_detector.h)
// on a video and its tip labels (frame,tool,x_px,y_px) and writes the model that `lapar track
// --detector model.yml` loads. Debian's OpenCV has no opencv_traincascade; this is lapar's own.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "app/cli/commands.h"
#include "media/error.h"
#include "media/frame_source.h"
#include "tracking/tools/tip_labels.h"
#include "tracking/tools/trained_detector.h"

namespace lapar {
namespace {

struct TrainArgs {
  std::string video, labels, output, frames;
  TipModelParams params;
};

// The labelled frames of the video inside the range (frames without labels have no tips and
// give negatives only).
TipTrainingSet readTrainingSet(const TrainArgs& args, const TipLabels& labels,
                               const FrameRange& range) {
  TipTrainingSet set;
  auto source = openFrameSource(args.video);
  int64_t last = -1;
  while (auto frame = source->read()) {
    last = frame->index;
    if (frame->index >= range.end || frame->index > labels.lastFrame()) break;
    if (!range.contains(frame->index)) continue;
    const auto it = labels.frames.find(frame->index);
    set.frames.push_back(frame->image.clone());
    set.tips.push_back(it == labels.frames.end() ? std::vector<TipLabel>{} : it->second);
  }
  if (labels.lastFrame() > last && range.contains(labels.lastFrame()))
    throw Error(labels.source + ": labels frame " + std::to_string(labels.lastFrame()) +
                ", but " + args.video + " ends at frame " + std::to_string(last));
  return set;
}

void checkLabelsInFrame(const TipTrainingSet& set, const TipLabels& labels) {
  for (size_t i = 0; i < set.frames.size(); ++i)
    for (const TipLabel& t : set.tips[i])
      if (t.tip_px.x < -0.5 || t.tip_px.y < -0.5 || t.tip_px.x > set.frames[i].cols - 0.5 ||
          t.tip_px.y > set.frames[i].rows - 0.5)
        throw Error(labels.source + ": tool " + t.tool + " at " + std::to_string(t.tip_px.x) +
                    "," + std::to_string(t.tip_px.y) + " is outside the " +
                    std::to_string(set.frames[i].cols) + "x" + std::to_string(set.frames[i].rows) +
                    " frame");
}

int runTrain(const TrainArgs& args) {
  const TipLabels labels = readTipLabels(args.labels);
  const FrameRange range = parseFrameRange("--frames", args.frames);
  const TipTrainingSet set = readTrainingSet(args, labels, range);
  checkLabelsInFrame(set, labels);
  TipModel model = trainTipModel(set, args.params, &std::cerr);
  model.provenance = args.video + " + " + args.labels +
                     (args.frames.empty() ? std::string() : " frames " + args.frames);
  saveTipModel(args.output, model);
  for (const TipModelPart& part : model.parts)
    std::fprintf(stderr, "%s: %d positives\n", part.tool.c_str(), part.positives);
  std::fprintf(stderr, "wrote %s (%zu instruments, %d negatives, %zu frames)\n",
               args.output.c_str(), model.parts.size(), model.negatives, set.frames.size());
  return 0;
}

}  // namespace

CommandRunner addTrainDetectorCommand(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand(
      "train-detector", "Train the tip detector (HOG + linear SVM per instrument) on labelled tips");
  cmd->add_option("--video", args->video, "Video the labels belong to")->required();
  cmd->add_option("--labels", args->labels,
                  "Tip labels CSV: frame,tool,x_px,y_px (frame from 0, one row per visible tip)")
      ->required();
  cmd->add_option("--output,-o", args->output, "Model file (OpenCV YAML) for track --detector")
      ->required();
  cmd->add_option("--frames", args->frames, "Train on frames FIRST:END only (END excluded)");
  TipModelParams& p = args->params;
  cmd->add_option("--window", p.window_px, "Window size in working pixels, multiple of 8 (64)");
  cmd->add_option("--work-width", p.work_width_px, "Frames are scaled to this width (384)");
  cmd->add_option("--positives-per-tip", p.positives_per_tip, "Augmented copies per tip (6)");
  cmd->add_option("--rotate", p.rotate_deg, "Positive rotations up to +- degrees (8)");
  cmd->add_option("--rescale", p.rescale, "Positive scale changes up to +- this fraction (0.25)");
  cmd->add_option("--negatives-per-frame", p.negatives_per_frame, "Random negatives (25)");
  cmd->add_option("--hard-rounds", p.hard_negative_rounds, "Hard-negative rounds (2)");
  cmd->add_option("--c", p.svm_c, "SVM C (0.05)");
  cmd->add_option("--seed", p.seed, "Random seed (1)");
  return [args] { return runTrain(*args); };
}

}  // namespace lapar
