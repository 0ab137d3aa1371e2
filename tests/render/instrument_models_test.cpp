// The instrument models that assets/models/make_instruments.py generates: every file loads
// through lapar's own glTF loader, has real-scale geometry (5 mm shafts ~300 mm long), jaws
// that open and close, a needle-driving animation whose needle goes through the pad and comes
// out beyond the wound with the thread on its swage; and reviewed goldens of a few of them under
// a fixed camera and light on llvmpipe.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>

#include <opencv2/core.hpp>

#include "lesson/player/model_placement.h"
#include "render/gl/gl_objects.h"
#include "render/models/gltf_model.h"
#include "render/models/gltf_pose.h"
#include "render/models/model_renderer.h"
#include "tests/render/gl_test.h"
#include "tests/support/golden_image.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

const char* const kModels[] = {"grasper",       "scissors",      "needle_holder",
                               "needle",        "loaded_needle", "needle_driving"};

// The models, generated once per test process into its own folder.
const std::filesystem::path& modelDir() {
  static const std::filesystem::path dir = [] {
    const auto out = test::suiteScratchDir("InstrumentModels");
    const auto script = test::sourceDir() / "assets" / "models" / "make_instruments.py";
    const test::CommandResult r =
        test::runCommand({"python3", script.string(), "--output", out.string()}, 120);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  }();
  return dir;
}

const ModelAsset& model(const std::string& name) {
  static std::map<std::string, ModelAsset> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, loadModel(modelDir() / (name + ".glb"))).first;
  return it->second;
}

int nodeNamed(const ModelAsset& m, const std::string& name) {
  for (size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes[i].name == name) return static_cast<int>(i);
  ADD_FAILURE() << "no node " << name << " in " << m.file;
  return 0;
}

cv::Vec3f apply(const cv::Matx44f& m, const cv::Vec3f& p) {
  const cv::Vec4f q = m * cv::Vec4f(p[0], p[1], p[2], 1);
  return {q[0], q[1], q[2]};
}

// The centre of a swept ring of the needle's mesh (ring 0: its tip; the last: its swage).
cv::Vec3f ringCentre(const ModelPrimitive& p, int ring, int ring_size = 12) {
  cv::Vec3f c(0, 0, 0);
  for (int k = 0; k < ring_size; ++k) c += p.positions[ring * ring_size + k];
  return c / ring_size;
}

TEST(InstrumentModels, EveryGeneratedFileLoadsWithNormalsAndMaterials) {
  for (const char* name : kModels) {
    SCOPED_TRACE(name);
    const ModelAsset& m = model(name);
    EXPECT_GT(m.triangleCount(), 2000u);
    EXPECT_LT(m.triangleCount(), 100000u);
    EXPECT_FALSE(m.materials.empty());
    for (const ModelMesh& mesh : m.meshes)
      for (const ModelPrimitive& p : mesh.primitives) {
        EXPECT_EQ(p.normals.size(), p.positions.size());
        EXPECT_GE(p.material, 0);
        for (const cv::Vec3f& n : p.normals) ASSERT_NEAR(cv::norm(n), 1.0, 1e-3);
      }
    for (const ModelMaterial& mat : m.materials) {
      EXPECT_GE(mat.metallic, 0.0f);
      EXPECT_LE(mat.roughness, 1.0f);
    }
  }
  EXPECT_EQ(model("needle").animations.size(), 0u);
  EXPECT_EQ(model("loaded_needle").animations.size(), 0u);
  EXPECT_EQ(model("needle_driving").skins.size(), 1u);
}

TEST(InstrumentModels, TheSameBytesOnEveryRun) {
  const auto again = test::scratchDir("InstrumentModels.Again");
  const auto script = test::sourceDir() / "assets" / "models" / "make_instruments.py";
  ASSERT_EQ(test::runCommand({"python3", script.string(), "--output", again.string(), "--only",
                              "grasper"}).exit_code, 0);
  EXPECT_EQ(test::readText(again / "grasper.glb"), test::readText(modelDir() / "grasper.glb"));
}

TEST(InstrumentModels, ShaftsAreFiveMillimetresAcrossAndThirtyCentimetresLong) {
  for (const char* name : {"grasper", "scissors", "needle_holder"}) {
    SCOPED_TRACE(name);
    const ModelAsset& m = model(name);
    const ModelMesh& shaft = m.meshes[m.nodes[nodeNamed(m, std::string(name) + "_shaft")].mesh];
    // Primitive 2 is the insulation sleeve (collar, pin, insulation, knob, handle).
    const ModelPrimitive& sleeve = shaft.primitives.at(2);
    EXPECT_NEAR(sleeve.max[0] - sleeve.min[0], 0.0052, 0.0003);
    EXPECT_NEAR(sleeve.max[1] - sleeve.min[1], 0.0052, 0.0003);
    EXPECT_NEAR(sleeve.max[2] - sleeve.min[2], 0.29, 0.01);
    EXPECT_GT(sleeve.min[2], 0.0f) << "the shaft runs along +z from the jaws";
  }
}

TEST(InstrumentModels, JawsOpenAndCloseInTheirAnimation) {
  for (const char* name : {"grasper", "scissors", "needle_holder"}) {
    SCOPED_TRACE(name);
    const ModelAsset& m = model(name);
    ASSERT_EQ(m.animations.size(), 1u);
    EXPECT_EQ(m.animations[0].name, "jaws");
    EXPECT_NEAR(m.animations[0].duration_s, 2.0, 1e-4);
    const int jaw_a = nodeNamed(m, std::string(name) + "_jaw_a");
    const int jaw_b = nodeNamed(m, std::string(name) + "_jaw_b");
    const ModelPrimitive& pa = m.meshes[m.nodes[jaw_a].mesh].primitives[0];
    // The tip: the jaw's vertex nearest -z.
    cv::Vec3f tip(0, 0, 1);
    for (const cv::Vec3f& p : pa.positions)
      if (p[2] < tip[2]) tip = p;
    const ModelPose closed = poseModel(m, 0, 0.0), open = poseModel(m, 0, 0.85);
    const cv::Vec3f tip_closed = apply(closed.world[jaw_a], tip);
    const cv::Vec3f tip_open = apply(open.world[jaw_a], tip);
    EXPECT_NEAR(tip_closed[2], 0.0, 0.0005) << "the closed jaws' tip is the origin";
    EXPECT_LT(tip_open[0], tip_closed[0] - 0.003) << "jaw a opens towards -x";
    EXPECT_NEAR(tip_open[1], tip_closed[1], 1e-5) << "in the plane of the plate";
    const cv::Vec3f back = apply(poseModel(m, 0, 1.99).world[jaw_a], tip);
    EXPECT_LT(cv::norm(back - tip_closed), 1e-4) << "closed again at the loop's end";
    const bool b_moves = std::string(name) != "needle_holder";
    EXPECT_EQ(cv::norm(open.world[jaw_b].col(0) - closed.world[jaw_b].col(0)) > 0.1, b_moves);
  }
}

TEST(InstrumentModels, NeedleDrivingGoesInAtTheEntryAndOutBeyondTheWound) {
  const ModelAsset& m = model("needle_driving");
  ASSERT_EQ(m.animations.size(), 1u);
  EXPECT_EQ(m.animations[0].name, "drive");
  const int needle = nodeNamed(m, "needle");
  const ModelPrimitive& wire = m.meshes[m.nodes[needle].mesh].primitives[0];
  const cv::Vec3f tip = ringCentre(wire, 0), swage = ringCentre(wire, 72);
  const int thread0 = m.skins[0].joints.front();
  const float top = 0.005f;  // the pad's upper surface
  float deepest = 1;
  for (double t = 0; t < 6.0; t += 0.1) {
    SCOPED_TRACE(t);
    const ModelPose pose = poseModel(m, 0, t, false);
    const cv::Vec3f p = apply(pose.world[needle], tip);
    const cv::Vec3f s = apply(pose.world[needle], swage);
    deepest = std::min(deepest, p[1]);
    // The thread's first joint rides on the swage.
    const cv::Vec3f j0(pose.world[thread0](0, 3), pose.world[thread0](1, 3), pose.world[thread0](2, 3));
    EXPECT_LT(cv::norm(j0 - s), 0.0003);
    EXPECT_GT(s[1], top) << "the swaged end never enters the pad";
    if (t < 0.8) {
      EXPECT_GT(p[1], top) << "approaching";
    }
    if (t > 1.6 && t < 2.8) {
      EXPECT_LT(p[1], top) << "inside the pad";
    }
    // The thread lies on the pad (or the plate), never in it.
    for (int joint : m.skins[0].joints) {
      const cv::Matx44f& w = pose.world[joint];
      if (std::abs(w(0, 3)) < 0.0164f && std::abs(w(2, 3)) < 0.0104f) {  // the flat top
        EXPECT_GT(w(1, 3), top) << "thread joint " << joint;
      }
      EXPECT_GT(w(1, 3), 0.0f) << "thread joint " << joint;
    }
  }
  EXPECT_LT(deepest, top - 0.0009) << "under the wound";
  const cv::Vec3f out = apply(poseModel(m, 0, 5.0, false).world[needle], tip);
  EXPECT_GT(out[1], top + 0.0005) << "out again";
  EXPECT_GT(out[2], 0.004) << "beyond the wound (the far side of z = 0)";
  const cv::Vec3f in = apply(poseModel(m, 0, 1.3, false).world[needle], tip);
  EXPECT_LT(in[2], -0.004) << "entered on the near side";
}

TEST(InstrumentModels, TheLoadedNeedleSitsAcrossTheJawsTwoThirdsFromItsPoint) {
  const ModelAsset& m = model("loaded_needle");
  const ModelPrimitive& wire = m.meshes.at(0).primitives.at(0);
  const cv::Vec3f grip = ringCentre(wire, 48);  // 2/3 of the 72 rings from the point
  EXPECT_LT(cv::norm(grip - cv::Vec3f(0, 0, 0.0025f)), 0.0001) << grip;
  EXPECT_LT(ringCentre(wire, 0)[1], -0.005f) << "the point turned away from +y";
  for (int ring : {0, 24, 72}) EXPECT_NEAR(ringCentre(wire, ring)[2], 0.0025, 1e-5) << "square to the shaft";
}

// Fixed camera and light: the plate 110 mm away, tilted 30 degrees (its top farther), a model
// standing on it at `at` (mm on the plate), turned `yaw` about the plate's normal.
class InstrumentGoldenTest : public test::GlTest {
 protected:
  static constexpr int kW = 320, kH = 240;

  cv::Mat render(const ModelAsset& asset, double time_s, cv::Vec2d at_mm, double yaw_deg,
                 double depth_mm = 110) {
    gl::Texture color = gl::Texture::create2D(GL_RGBA8, kW, kH);
    gl::Framebuffer fbo = gl::Framebuffer::createWithColor(color);
    gl::Renderbuffer depth = gl::Renderbuffer::create(GL_DEPTH24_STENCIL8, kW, kH);
    fbo.attachDepth(depth);
    fbo.checkComplete("instrument golden");
    ModelRenderer renderer;
    ModelCamera camera;
    camera.camera_matrix = intrinsicsFromFov({kW, kH}, 70);
    camera.image_size = {kW, kH};
    fbo.bind();
    glViewport(0, 0, kW, kH);
    glClearColor(0, 0, 0, 0);
    glClearDepth(1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const double tilt = 30 * CV_PI / 180, yaw = yaw_deg * CV_PI / 180;
    const cv::Matx44d plane_to_camera(1, 0, 0, 0,                                  //
                                      0, std::cos(tilt), -std::sin(tilt), 0,        //
                                      0, std::sin(tilt), std::cos(tilt), depth_mm,  //
                                      0, 0, 0, 1);
    const cv::Matx44d place(std::cos(yaw), -std::sin(yaw), 0, at_mm[0],  //
                            std::sin(yaw), std::cos(yaw), 0, at_mm[1],   //
                            0, 0, 1, 0, 0, 0, 0, 1);
    // glTF +y along the plate's normal towards the camera, +z along the plate's y; metres -> mm.
    const cv::Matx44d axes(1000, 0, 0, 0, 0, 0, 1000, 0, 0, -1000, 0, 0, 0, 0, 0, 1);
    GpuModel gpu(std::make_shared<const ModelAsset>(asset));
    renderer.draw(gpu, poseModel(asset, asset.animations.empty() ? -1 : 0, time_s),
                  cv::Matx44f(plane_to_camera * place * axes), camera);
    cv::Mat rgba(kH, kW, CV_8UC4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, kW, kH, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
    return rgba;
  }
};

TEST_F(InstrumentGoldenTest, GrasperWithItsJawsOpen) {
  const cv::Mat out = render(model("grasper"), 0.85, {-4, -4}, -35, 45);
  EXPECT_TRUE(test::matchesGolden("instrument_grasper_open", out, {3, 0.003}));
}

TEST_F(InstrumentGoldenTest, ScissorsHalfOpen) {
  const cv::Mat out = render(model("scissors"), 0.35, {-4, -4}, -35, 45);
  EXPECT_TRUE(test::matchesGolden("instrument_scissors", out, {3, 0.003}));
}

TEST_F(InstrumentGoldenTest, NeedleDrivingMidway) {
  const cv::Mat out = render(model("needle_driving"), 2.8, {0, 0}, -20, 55);
  EXPECT_TRUE(test::matchesGolden("instrument_needle_driving", out, {3, 0.003}));
}

}  // namespace
}  // namespace lapar
