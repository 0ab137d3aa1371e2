// `lapar track --tips`, `lapar train-detector` and `lapar metrics` chained on a `lapar synth`
// video: the tips CSV has its header and one row per frame and instrument, metrics reads it,
// a model trained on the truth's tips loads into track, and bad input names file and line.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "tests/support/test_support.h"

namespace lapar {
namespace {

using Rows = std::vector<std::vector<std::string>>;
using test::readCsv;

class TipsCommands : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::suiteScratchDir("tips_commands");
    const auto r = test::runLapar({"synth", "--output", path("synth.mp4"), "--truth", path("truth.csv"),
                          "--seconds", "2", "--size", "384x288", "--tools", "2", "--seed", "5"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static std::string path(const std::string& name) { return (dir_ / name).string(); }
  static std::filesystem::path dir_;
};
std::filesystem::path TipsCommands::dir_;

TEST_F(TipsCommands, TrackWritesTipsThatMetricsReads) {
  const auto r = test::runLapar({"track", "--input", path("synth.mp4"), "--tips", path("tips.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Rows rows = readCsv(path("tips.csv"));
  ASSERT_FALSE(rows.empty());
  std::string header;
  for (size_t i = 0; i < rows[0].size(); ++i) header += (i ? "," : "") + rows[0][i];
  EXPECT_EQ(header, "frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence");
  ASSERT_EQ(rows.size(), 1 + 60 * 2u);  // 2 s at 30 fps, left and right
  std::map<std::string, int> states;
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 10u) << "row " << i;
    EXPECT_EQ(rows[i][0], std::to_string((i - 1) / 2));
    EXPECT_EQ(rows[i][2], i % 2 ? "left" : "right");
    EXPECT_TRUE(rows[i][5].empty() && rows[i][6].empty() && rows[i][7].empty());  // no mm
    ++states[rows[i][8]];
    EXPECT_EQ(rows[i][3].empty(), rows[i][8] == "out_of_view") << "row " << i;
  }
  EXPECT_EQ(states.size(), states.count("visible") + states.count("occluded") +
                               states.count("out_of_view"));
  EXPECT_GT(states["visible"], 20);

  const auto m = test::runLapar({"metrics", "--tracks", path("tips.csv"), "--json", path("m.json")});
  ASSERT_EQ(m.exit_code, 0) << m.output;
  std::ifstream json(path("m.json"));
  const std::string text((std::istreambuf_iterator<char>(json)), {});
  EXPECT_NE(text.find("\"units\": \"px\""), std::string::npos) << text.substr(0, 200);
  EXPECT_NE(text.find("\"left\""), std::string::npos);
  EXPECT_NE(text.find("\"right\""), std::string::npos);
}

// labels.csv (frame,tool,x_px,y_px) from synth's truth: left_x_px,left_y_px,left_visible,...
void writeLabels(const std::string& truth, const std::string& labels) {
  const Rows rows = readCsv(truth);
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < rows[0].size(); ++i) col[rows[0][i]] = i;
  std::ofstream out(labels);
  out << "frame,tool,x_px,y_px\n";
  for (size_t r = 1; r < rows.size(); ++r)
    for (const std::string tool : {"left", "right"})
      if (rows[r][col[tool + "_visible"]] == "1")
        out << rows[r][0] << "," << tool << "," << rows[r][col[tool + "_x_px"]] << ","
            << rows[r][col[tool + "_y_px"]] << "\n";
}

TEST_F(TipsCommands, TrainDetectorMakesAModelThatTrackLoads) {
  writeLabels(path("truth.csv"), path("labels.csv"));
  const auto t = test::runLapar({"train-detector", "--video", path("synth.mp4"), "--labels",
                        path("labels.csv"), "--output", path("model.yml"), "--frames", "0:40"});
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_NE(t.output.find("left:"), std::string::npos) << t.output;
  EXPECT_NE(t.output.find("right:"), std::string::npos) << t.output;
  const auto r = test::runLapar({"track", "--input", path("synth.mp4"), "--detector", path("model.yml"),
                        "--tips", path("trained_tips.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("hog+svm detector"), std::string::npos) << r.output;
  EXPECT_EQ(readCsv(path("trained_tips.csv")).size(), 1 + 60 * 2u);
}

TEST_F(TipsCommands, BadLabelsAndDetectorsSayWhereAndWhy) {
  std::ofstream(path("bad_labels.csv")) << "frame,tool,x_px,y_px\n0,left,10,20\n1,left,ten,20\n";
  const auto t = test::runLapar({"train-detector", "--video", path("synth.mp4"), "--labels",
                        path("bad_labels.csv"), "--output", path("bad.yml")});
  EXPECT_EQ(t.exit_code, 1);
  EXPECT_NE(t.output.find(path("bad_labels.csv") + ":3:8: x_px: expected a number"),
            std::string::npos)
      << t.output;
  std::ofstream(path("header.csv")) << "frame,x,y\n";
  const auto h = test::runLapar({"train-detector", "--video", path("synth.mp4"), "--labels",
                        path("header.csv"), "--output", path("bad.yml")});
  EXPECT_NE(h.output.find(":1:1: expected the header frame,tool,x_px,y_px"), std::string::npos)
      << h.output;
  const auto d = test::runLapar({"track", "--input", path("synth.mp4"), "--detector", "sift", "--tips",
                        path("x.csv")});
  EXPECT_EQ(d.exit_code, 2);
  EXPECT_NE(d.output.find("unknown detector 'sift'"), std::string::npos) << d.output;
  const auto n = test::runLapar({"track", "--input", path("synth.mp4")});
  EXPECT_EQ(n.exit_code, 2);
  EXPECT_NE(n.output.find("nothing to track"), std::string::npos) << n.output;
}

}  // namespace
}  // namespace lapar
