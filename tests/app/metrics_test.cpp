// `lapar metrics` end to end: JSON as docs/METRICS.md gives it (null where not available), the CSV,
// the self-contained report checked in headless Chromium (elements there, no console errors,
// a screenshot), PNG plots, and clear errors for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> lapar(std::vector<std::string> args) {
  args.insert(args.begin(), test::laparBinary().string());
  return args;
}

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// Two hands on 3D paths at 50 Hz for 30 s, the left one unseen from 12 to 14 s and resting
// from 20 to 24 s; lengths in metres (the generic CSV).
std::string tracksInMetres() {
  std::ostringstream s;
  s << "t_s,tool,x,y,z\n";
  for (int i = 0; i <= 1500; ++i) {
    const double t = i / 50.0;
    for (const char* tool : {"left", "right"}) {
      const bool left = tool[0] == 'l';
      if (left && t > 12 && t < 14) {
        s << t << "," << tool << ",,,\n";
        continue;
      }
      const double w = left && t > 20 && t < 24 ? 0.0 : 0.8;
      const double a = (left ? 0.03 : 0.04) * std::cos(w * t), b = 0.02 * std::sin(w * t);
      s << t << "," << tool << "," << a << "," << b << "," << 0.08 + 0.01 * std::sin(0.5 * t)
        << "\n";
    }
  }
  return s.str();
}

class MetricsCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratchDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    write(dir_ / "tracks.csv", tracksInMetres());
    write(dir_ / "steps.csv", "step,t_start_s,t_end_s\nreach,0,15\nrest,15,30\n");
    write(dir_ / "bands.json",
          R"({"label": "Example experts", "units": "mm",
              "metrics": {"mean_speed": {"good": [10, 40], "acceptable": [5, 60]},
                          "idle_time_pct": {"good": [null, 10], "acceptable": [null, 20]}}})");
  }
  fs::path dir_;
};

TEST_F(MetricsCommand, JsonCsvAndReport) {
  const auto r = test::runCommand(lapar(
      {"metrics", "--tracks", (dir_ / "tracks.csv").string(), "--units", "m", "--steps",
       (dir_ / "steps.csv").string(), "--dominant", "left", "--json", (dir_ / "out.json").string(),
       "--csv", (dir_ / "out.csv").string(), "--report", (dir_ / "report.html").string(),
       "--reference-bands", (dir_ / "bands.json").string()}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(read(dir_ / "out.json"));
  EXPECT_EQ(j["units"], "mm");  // metres in, millimetres out
  const char* keys[] = {"time_s", "path_length", "depth", "mean_speed", "mean_acceleration",
                        "mean_jerk", "motion_smoothness", "normalised_jerk",
                        "log_dimensionless_jerk", "idle_time_pct", "economy_of_area",
                        "economy_of_volume", "number_of_movements", "distance_efficiency",
                        "out_of_view_pct", "working_volume"};
  for (const char* tool : {"left", "right"})
    for (const char* key : keys) EXPECT_TRUE(j["tools"][tool][key].is_number()) << tool << key;
  // The right hand: an ellipse of 40 x 20 mm at 0.8 rad/s, so speeds of 16..32 mm/s.
  EXPECT_GT(j["tools"]["right"]["mean_speed"].get<double>(), 16);
  EXPECT_LT(j["tools"]["right"]["mean_speed"].get<double>(), 32);
  EXPECT_NEAR(j["tools"]["left"]["out_of_view_pct"].get<double>(), 100.0 * 2 / 30, 0.5);
  EXPECT_GT(j["tools"]["left"]["idle_time_pct"].get<double>(), 100.0 * 3.5 / 30);
  EXPECT_TRUE(j["bimanual_dexterity"].is_number());
  ASSERT_EQ(j["steps"].size(), 2u);
  EXPECT_EQ(j["steps"][1]["id"], "rest");
  EXPECT_TRUE(j["steps"][1]["tools"]["left"]["path_length"].is_number());
  EXPECT_EQ(j["hands"]["dominant"]["tool"], "left");
  EXPECT_EQ(j["metric_units"]["working_volume"], "mm^3");

  const std::string csv = read(dir_ / "out.csv");
  EXPECT_EQ(csv.rfind("scope,step,tool,time_s (s),path_length (mm)", 0), 0u);
  EXPECT_NE(csv.find("\nstep,rest,average,"), std::string::npos);

  const std::string html = read(dir_ / "report.html");
  // Self-contained: nothing to load (the SVG namespace URI is a name, not a resource).
  for (const char* external : {"src=", "href=", "url(", "<script", "<link", "@import"})
    EXPECT_EQ(html.find(external), std::string::npos) << external;
  for (const char* png : {"report_speed_left.png", "report_speed_right.png",
                          "report_path_length.png", "report_trajectory.png"})
    EXPECT_GT(fs::file_size(dir_ / "report_plots" / png), 5000u) << png;
}

TEST_F(MetricsCommand, ReportOpensInHeadlessChromium) {
  const char* chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium)) GTEST_SKIP() << "chromium is not installed (./run installs it)";
  ASSERT_EQ(test::runCommand(lapar({"metrics", "--tracks", (dir_ / "tracks.csv").string(),
                                    "--units", "m", "--steps", (dir_ / "steps.csv").string(),
                                    "--report", (dir_ / "report.html").string(),
                                    "--reference-bands", (dir_ / "bands.json").string()}))
                .exit_code,
            0);
  const std::string url = "file://" + fs::absolute(dir_ / "report.html").string();
  const auto browse = [&](const std::string& profile, std::vector<std::string> extra) {
    std::vector<std::string> argv = {chromium, "--headless", "--no-sandbox", "--disable-gpu",
                                     "--disable-quic", "--no-first-run",
                                     "--disable-background-networking",
                                     "--disable-component-update", "--disable-sync",
                                     "--hide-scrollbars", "--user-data-dir=" + (dir_ / profile).string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    argv.push_back(url);
    return test::runCommand(argv, 120);
  };
  const auto dom = browse("profile-dom", {"--dump-dom", "--enable-logging=stderr", "--v=0"});
  ASSERT_EQ(dom.exit_code, 0) << dom.output;
  for (const char* expected : {"<h1>Training-run report</h1>", "id=\"summary\"", "id=\"steps\"",
                               "<svg", "class=\"plot\"", "Bimanual dexterity", "Example experts",
                               "class=\"good\"", "id=\"quality\"", "reach", "rest"})
    EXPECT_NE(dom.output.find(expected), std::string::npos) << expected;
  // Console messages (script errors, failed loads) are logged as CONSOLE lines.
  EXPECT_EQ(dom.output.find(":CONSOLE("), std::string::npos) << dom.output;
  EXPECT_EQ(dom.output.find("Failed to load resource"), std::string::npos);

  const fs::path shot = dir_ / "report_screenshot.png";
  const auto s = browse("profile-shot", {"--screenshot=" + shot.string(), "--window-size=1100,3000"});
  ASSERT_EQ(s.exit_code, 0) << s.output;
  EXPECT_GT(fs::file_size(shot), 50000u);
}

TEST_F(MetricsCommand, PixelTracksHaveNullDepth) {
  write(dir_ / "tips.csv",
        "frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence\n" + [] {
          std::string rows;
          for (int i = 0; i < 120; ++i)
            rows += std::to_string(i) + "," + std::to_string(i / 30.0) + ",right," +
                    std::to_string(640 + 100 * std::cos(i / 30.0)) + "," +
                    std::to_string(360 + 100 * std::sin(i / 30.0)) + ",,,,visible,0.9\n";
          return rows;
        }());
  const auto r = test::runCommand(lapar({"metrics", "--tracks", (dir_ / "tips.csv").string(),
                                         "--image-size", "1280x720", "--json",
                                         (dir_ / "out.json").string()}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(read(dir_ / "out.json"));
  EXPECT_EQ(j["units"], "px");
  EXPECT_TRUE(j["tools"]["right"]["depth"].is_null());
  EXPECT_TRUE(j["tools"]["right"]["economy_of_volume"].is_null());
  EXPECT_TRUE(j["bimanual_dexterity"].is_null());  // one hand only
  EXPECT_NEAR(j["tools"]["right"]["mean_speed"].get<double>(), 100.0, 2.0);
  EXPECT_EQ(j["metric_units"]["working_volume"], "px^2");
}

TEST_F(MetricsCommand, ClearErrors) {
  write(dir_ / "bad.csv", "t_s,tool,x,y\n0,left,1,2\n0.1,left,x1,2\n");
  auto r = test::runCommand(lapar({"metrics", "--tracks", (dir_ / "bad.csv").string(), "--units",
                                   "mm", "--json", (dir_ / "o.json").string()}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("bad.csv:3:10: x: expected a number, got \"x1\""), std::string::npos)
      << r.output;
  r = test::runCommand(lapar({"metrics", "--tracks", (dir_ / "tracks.csv").string(), "--json",
                              (dir_ / "o.json").string()}));
  EXPECT_EQ(r.exit_code, 2);  // the generic CSV needs --units
  EXPECT_NE(r.output.find("--units"), std::string::npos) << r.output;
  write(dir_ / "short.csv", "t_s,tool,x,y\n0,left,1,2\n0.02,left,2,2\n0.04,left,3,2\n");
  r = test::runCommand(lapar({"metrics", "--tracks", (dir_ / "short.csv").string(), "--units",
                              "mm", "--json", (dir_ / "o.json").string()}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("not enough data"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "o.json"));
}

}  // namespace
}  // namespace lapar
