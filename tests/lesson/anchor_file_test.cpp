// anchors.json: what parses, and that every mistake names the file, the JSON path and the fix.
#include <gtest/gtest.h>

#include <fstream>

#include "lesson/format/anchor_file.h"
#include "media/error.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

// The message of the Error that parsing `json` throws ("" when it does not throw).
std::string errorOf(const std::string& json) {
  try {
    parseAnchorJson(json, "anchors.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(AnchorFile, ParsesPointsRectsAndPolygons) {
  const AnchorFile f = parseAnchorJson(
      R"({"reference_frame": 12, "anchors": [
           {"id": "a0", "point": [100, 80], "radius": 25},
           {"id": "a1", "rect": [10, 20, 30, 40], "model": "similarity"},
           {"id": "a2", "polygon": [[0, 0], [60, 0], [60, 30], [0, 30]], "model": "translation"},
           {"id": "a3", "point": [5.5, 6.25]}]})",
      "anchors.json");
  EXPECT_EQ(f.reference_frame, 12);
  ASSERT_EQ(f.anchors.size(), 4u);
  EXPECT_EQ(f.anchors[0].id, "a0");
  EXPECT_EQ(f.anchors[0].region.shape, RegionShape::kPoint);
  EXPECT_EQ(f.anchors[0].region.point, cv::Point2d(100, 80));
  EXPECT_NEAR(boundingBox(f.anchors[0].region.outline).width, 50.0, 0.5);
  EXPECT_EQ(f.anchors[0].model, MotionModel::kHomography);
  EXPECT_EQ(f.anchors[1].model, MotionModel::kSimilarity);
  EXPECT_EQ(f.anchors[2].region.point, cv::Point2d(30, 15));  // the centroid
  EXPECT_EQ(f.anchors[2].model, MotionModel::kTranslation);
  EXPECT_NEAR(boundingBox(f.anchors[3].region.outline).width, 2 * kDefaultAnchorRadiusPx, 0.5);
}

TEST(AnchorFile, ReferenceFrameDefaultsToZero) {
  EXPECT_EQ(parseAnchorJson(R"({"anchors": [{"id": "a", "point": [1, 2]}]})", "x").reference_frame,
            0);
}

TEST(AnchorFile, EmptyRegionsSayWhereAndWhy) {
  EXPECT_EQ(errorOf(R"({"anchors": [{"id": "a", "point": [1, 2]},
                                    {"id": "b", "polygon": [[0, 0], [1, 1]]}]})"),
            "anchors.json: /anchors/1/polygon: needs at least 3 points");
  EXPECT_EQ(errorOf(R"({"anchors": [{"id": "a", "polygon": [[0, 0], [5, 5], [10, 10]]}]})"),
            "anchors.json: /anchors/0/polygon: has no area (its points are collinear or repeated)");
  EXPECT_EQ(errorOf(R"({"anchors": [{"id": "a", "point": [1, 2], "radius": 0}]})"),
            "anchors.json: /anchors/0/radius: must be a positive number of pixels");
  EXPECT_EQ(errorOf(R"({"anchors": [{"id": "a", "rect": [1, 2, 0, 5]}]})"),
            "anchors.json: /anchors/0/rect: needs a positive width and height");
  EXPECT_EQ(errorOf(R"({"anchors": []})"), "anchors.json: /anchors: needs at least one anchor");
  EXPECT_EQ(errorOf(R"({"anchors": [{"id": "a"}]})"),
            "anchors.json: /anchors/0: needs a region: one of \"point\", \"rect\" or \"polygon\"");
}

TEST(AnchorFile, UnknownModelAndKeys) {
  EXPECT_EQ(errorOf(R"({"anchors": [{"id": "a", "point": [1, 2], "model": "affine"}]})"),
            "anchors.json: /anchors/0/model: unknown model \"affine\": expected homography, "
            "similarity or translation");
  EXPECT_EQ(errorOf(R"({"anchors": [{"id": "a", "point": [1, 2], "radus": 3}]})"),
            "anchors.json: /anchors/0/radus: unknown key; expected id, point, radius, rect, "
            "polygon or model");
  EXPECT_EQ(errorOf(R"({"anchor": []})"),
            "anchors.json: /anchor: unknown key; expected reference_frame or anchors");
}

TEST(AnchorFile, BadValues) {
  EXPECT_EQ(errorOf(R"({"anchors": [{"id": "a", "point": [1]}]})"),
            "anchors.json: /anchors/0/point: must be [x, y] (two numbers)");
  EXPECT_EQ(errorOf(R"({"anchors": [{"id": "a", "point": ["1", 2]}]})"),
            "anchors.json: /anchors/0/point/0: must be a number, not string");
  EXPECT_EQ(errorOf(R"({"anchors": [{"id": "a", "point": [1, 2]}, {"id": "a", "point": [3, 4]}]})"),
            "anchors.json: /anchors/1/id: \"a\" is used twice");
  EXPECT_EQ(errorOf(R"({"anchors": [{"point": [1, 2]}]})"),
            "anchors.json: /anchors/0: needs an \"id\"");
  EXPECT_EQ(errorOf(R"({"reference_frame": -1, "anchors": [{"id": "a", "point": [1, 2]}]})"),
            "anchors.json: /reference_frame: must be a frame index (an integer >= 0)");
  EXPECT_EQ(errorOf(R"({"anchors": [{"id": "a", "point": [1, 2], "rect": [0, 0, 4, 4]}]})"),
            "anchors.json: /anchors/0: has more than one of \"point\", \"rect\" and \"polygon\"");
}

TEST(AnchorFile, MalformedJsonSaysWhere) {
  const std::string e = errorOf("{\"anchors\": [{\"id\": \"a\", \"point\": [1, 2]}\n");
  EXPECT_EQ(e.rfind("anchors.json: not valid JSON: ", 0), 0u) << e;
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
}

TEST(AnchorFile, RegionsOutsideTheFrame) {
  const AnchorFile f = parseAnchorJson(
      R"({"anchors": [{"id": "in", "point": [600, 320], "radius": 40},
                      {"id": "out", "point": [700, 100]}]})",
      "anchors.json");
  try {
    checkAnchorsInFrame(f, {640, 360});
    FAIL() << "accepted an anchor outside the frame";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "anchors.json: /anchors/1: anchor 'out' lies outside the 640x360 reference frame");
  }
  // Its centre inside, but only about a third of it (a corner of the frame).
  const AnchorFile corner = parseAnchorJson(
      R"({"anchors": [{"id": "c", "rect": [616, 336, 40, 40]}]})", "anchors.json");
  try {
    checkAnchorsInFrame(corner, {640, 360});
    FAIL() << "accepted an anchor mostly outside the frame";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "anchors.json: /anchors/0: less than half of anchor 'c' lies inside "
                           "the 640x360 reference frame");
  }
  EXPECT_NO_THROW(checkAnchorsInFrame(parseAnchorJson(
      R"({"anchors": [{"id": "ok", "point": [5, 5], "radius": 8}]})", "a"), {640, 360}));
}

TEST(AnchorFile, ReadsFilesAndNamesMissingOnes) {
  const auto dir = test::scratchDir("AnchorFile.ReadsFiles");
  const auto path = (dir / "anchors.json").string();
  std::ofstream(path) << R"({"anchors": [{"id": "a", "point": [1, 2]}]})";
  EXPECT_EQ(readAnchorFile(path).anchors.size(), 1u);
  EXPECT_EQ(readAnchorFile(path).source, path);
  try {
    readAnchorFile((dir / "missing.json").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.json: cannot read"), std::string::npos);
  }
}

}  // namespace
}  // namespace lapar
