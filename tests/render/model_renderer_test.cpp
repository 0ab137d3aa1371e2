// Drawing glTF models on llvmpipe: projection with OpenCV intrinsics, face culling and double
// sides, depth between primitives, unlit colour encoding, blending, skinning, and a reviewed
// golden of a lit, textured sphere.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include "render/gl/gl_objects.h"
#include "render/models/gltf_model.h"
#include "render/models/model_renderer.h"
#include "tests/render/gl_test.h"
#include "tests/render/gltf_builder.h"
#include "tests/support/golden_image.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

using test::GltfBuilder;
const cv::Size kSize(320, 240);

// A square of half-size `h` at depth z in the camera frame, facing the camera.
std::vector<float> square(float h, float z, float dx = 0) {
  return {dx - h, -h, z, dx + h, -h, z, dx + h, h, z, dx - h, h, z};
}
const std::vector<uint16_t> kFront = {0, 3, 2, 0, 2, 1};  // normal towards the camera (-z)
const std::vector<uint16_t> kBack = {0, 1, 2, 0, 2, 3};

class ModelRendererTest : public test::GlTest {
 protected:
  void SetUp() override {
    GlTest::SetUp();
    color_ = gl::Texture::create2D(GL_RGBA8, kSize.width, kSize.height);
    fbo_ = gl::Framebuffer::createWithColor(color_);
    depth_ = gl::Renderbuffer::create(GL_DEPTH24_STENCIL8, kSize.width, kSize.height);
    fbo_.attachDepth(depth_);
    fbo_.checkComplete("model test");
    camera_.camera_matrix = intrinsicsFromFov(kSize, 60);
    camera_.image_size = kSize;
    renderer_ = std::make_unique<ModelRenderer>();
  }

  cv::Mat render(const ModelAsset& asset, double time_s = 0, int animation = -1) {
    fbo_.bind();
    glViewport(0, 0, kSize.width, kSize.height);
    glClearColor(0, 0, 0, 0);
    glClearDepth(1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    GpuModel model(std::make_shared<const ModelAsset>(asset));
    renderer_->draw(model, poseModel(asset, animation, time_s), cv::Matx44f::eye(), camera_);
    cv::Mat rgba(kSize, CV_8UC4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, kSize.width, kSize.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
    return rgba;
  }

  ModelAsset build(GltfBuilder& b, const std::string& name) {
    return loadModel(b.writeGltf(test::scratchDir("ModelRenderer." + name)));
  }

  void unlit(GltfBuilder& b, std::vector<double> color, const char* alpha = "OPAQUE",
             bool double_sided = false) {
    b.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", color}}},
                            {"alphaMode", alpha}, {"doubleSided", double_sided},
                            {"extensions", {{"KHR_materials_unlit", nlohmann::json::object()}}}}};
    b.primitive()["material"] = 0;
  }

  gl::Texture color_;
  gl::Framebuffer fbo_;
  gl::Renderbuffer depth_;
  ModelCamera camera_;
  std::unique_ptr<ModelRenderer> renderer_;  // after the context is current
};

TEST_F(ModelRendererTest, ProjectsWithTheCameraIntrinsics) {
  GltfBuilder b;
  b.triangleMesh(square(20, 100), kFront);
  unlit(b, {0.5, 0.25, 1, 1});
  const cv::Mat out = render(build(b, "Project"));
  // Edges at cx +- f * 20 / 100 (f = 277.1, cx = 159.5): 104.1 and 214.9.
  EXPECT_GT(out.at<cv::Vec4b>(120, 106)[3], 250);
  EXPECT_EQ(out.at<cv::Vec4b>(120, 102)[3], 0);
  EXPECT_GT(out.at<cv::Vec4b>(120, 213)[3], 250);
  EXPECT_EQ(out.at<cv::Vec4b>(120, 217)[3], 0);
  // Unlit colour, gamma-encoded like the video: linear 0.5 / 0.25 / 1 -> 188 / 137 / 255.
  const cv::Vec4b c = out.at<cv::Vec4b>(120, 160);
  EXPECT_NEAR(c[0], 188, 2);
  EXPECT_NEAR(c[1], 137, 2);
  EXPECT_EQ(c[2], 255);
}

TEST_F(ModelRendererTest, BackFacesAreCulledUnlessDoubleSided) {
  GltfBuilder back;
  back.triangleMesh(square(20, 100), kBack);
  unlit(back, {1, 1, 1, 1});
  EXPECT_EQ(render(build(back, "Back")).at<cv::Vec4b>(120, 160)[3], 0);
  unlit(back, {1, 1, 1, 1}, "OPAQUE", true);
  EXPECT_GT(render(build(back, "BackDouble")).at<cv::Vec4b>(120, 160)[3], 250);
}

TEST_F(ModelRendererTest, NearerSurfacesHideFartherOnes) {
  GltfBuilder b;
  b.triangleMesh(square(10, 100), kFront);  // near, small
  // A second primitive: far and large, drawn after the near one.
  nlohmann::json far = {{"attributes", {{"POSITION", b.floats(square(150, 300), "VEC3", 3)}}},
                        {"indices", b.indices(kFront)}, {"material", 1}};
  b.json["meshes"][0]["primitives"].push_back(far);
  unlit(b, {1, 0, 0, 1});
  b.json["materials"].push_back({{"pbrMetallicRoughness", {{"baseColorFactor", {0, 1, 0, 1}}}},
                                 {"extensions", {{"KHR_materials_unlit", nlohmann::json::object()}}}});
  const cv::Mat out = render(build(b, "Depth"));
  EXPECT_EQ(out.at<cv::Vec4b>(120, 160), cv::Vec4b(255, 0, 0, 255)) << "the near square";
  EXPECT_EQ(out.at<cv::Vec4b>(120, 60), cv::Vec4b(0, 255, 0, 255)) << "the far one around it";
}

TEST_F(ModelRendererTest, BlendedMaterialsArePremultiplied) {
  GltfBuilder b;
  b.triangleMesh(square(20, 100), kFront);
  unlit(b, {1, 1, 1, 0.5}, "BLEND");
  const cv::Vec4b c = render(build(b, "Blend")).at<cv::Vec4b>(120, 160);
  EXPECT_NEAR(c[3], 128, 1);
  EXPECT_NEAR(c[0], 128, 1);
  unlit(b, {1, 1, 1, 0.4}, "MASK");  // below the 0.5 cutoff: not drawn
  EXPECT_EQ(render(build(b, "Mask")).at<cv::Vec4b>(120, 160)[3], 0);
}

TEST_F(ModelRendererTest, SkinnedVerticesFollowTheirJoint) {
  GltfBuilder b;
  b.triangleMesh(square(10, 100), kFront);
  unlit(b, {1, 1, 1, 1});
  b.primitive()["attributes"]["JOINTS_0"] =
      b.accessor(std::vector<uint8_t>(16, 0), "VEC4", 5121, 4);
  b.primitive()["attributes"]["WEIGHTS_0"] =
      b.floats({1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4", 4);
  b.json["nodes"] = {{{"mesh", 0}, {"skin", 0}}, {{"translation", {40, 0, 0}}}};
  b.json["scenes"] = {{{"nodes", {0, 1}}}};
  // Bound with the joint at x = 40 (inverse bind = translate -40): at rest it draws in place;
  // the joint node is then moved to x = 0 by an animation, taking the square 40 mm left.
  b.json["skins"] = {{{"joints", {1}},
                      {"inverseBindMatrices",
                       b.floats({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -40, 0, 0, 1}, "MAT4", 16)}}};
  const int t = b.floats({0, 1}, "SCALAR", 1);
  const int v = b.floats({40, 0, 0, 0, 0, 0}, "VEC3", 3);
  nlohmann::json anim;
  anim["samplers"] = nlohmann::json::array({{{"input", t}, {"output", v}}});
  anim["channels"] = nlohmann::json::array({{{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}}});
  b.json["animations"] = nlohmann::json::array({anim});
  const ModelAsset asset = build(b, "Skin");
  EXPECT_GT(render(asset, 0, 0).at<cv::Vec4b>(120, 160)[3], 250) << "at rest, in place";
  const cv::Mat moved = render(asset, 0.99, 0);  // 1 s would loop back to the start
  EXPECT_EQ(moved.at<cv::Vec4b>(120, 160)[3], 0);
  EXPECT_GT(moved.at<cv::Vec4b>(120, 160 - 111)[3], 250) << "39.6 mm left at 100 mm: 110 px";
}

// A UV sphere with normals, texture coordinates and a checker texture.
ModelAsset litSphere(const std::string& dir) {
  std::vector<float> pos, nrm, uv;
  std::vector<uint16_t> idx;
  const int rings = 24, segments = 48;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segments; ++s) {
      const float th = static_cast<float>(CV_PI * r / rings), ph = static_cast<float>(2 * CV_PI * s / segments);
      const float x = std::sin(th) * std::cos(ph), y = -std::cos(th), z = std::sin(th) * std::sin(ph);
      pos.insert(pos.end(), {40 * x, 40 * y, 40 * z + 150});
      nrm.insert(nrm.end(), {x, y, z});
      uv.insert(uv.end(), {static_cast<float>(s) / segments, static_cast<float>(r) / rings});
    }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const uint16_t a = r * (segments + 1) + s, b = a + segments + 1;
      idx.insert(idx.end(), {a, static_cast<uint16_t>(a + 1), b, static_cast<uint16_t>(a + 1),
                             static_cast<uint16_t>(b + 1), b});
    }
  GltfBuilder g;
  g.triangleMesh(pos, idx);
  g.primitive()["attributes"]["NORMAL"] = g.floats(nrm, "VEC3", 3);
  g.primitive()["attributes"]["TEXCOORD_0"] = g.floats(uv, "VEC2", 2);
  cv::Mat checker(64, 128, CV_8UC3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 128; ++x)
      checker.at<cv::Vec3b>(y, x) = ((x / 16 + y / 16) % 2) ? cv::Vec3b(40, 160, 230) : cv::Vec3b(230, 230, 230);
  const std::filesystem::path folder = test::scratchDir(dir);
  cv::imwrite((folder / "checker.png").string(), checker);
  g.json["images"] = {{{"uri", "checker.png"}}};
  g.json["textures"] = {{{"source", 0}}};
  g.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}},
                                                    {"metallicFactor", 0.0}, {"roughnessFactor", 0.45}}}}};
  g.primitive()["material"] = 0;
  return loadModel(g.writeGltf(folder));
}

TEST_F(ModelRendererTest, LitTexturedSphereGolden) {
  const cv::Mat out = render(litSphere("ModelRenderer.Sphere"));
  test::writeRgbaPng((test::scratchDir("ModelRenderer.SpherePng") / "sphere.png").string(), out);
  EXPECT_TRUE(test::matchesGolden("model_sphere", out, {3, 0.002}));
  // Lit from above left: the upper-left of the sphere is brighter than the lower-right.
  const cv::Vec4b upper_left = out.at<cv::Vec4b>(95, 135), lower_right = out.at<cv::Vec4b>(145, 185);
  EXPECT_GT(upper_left[0] + upper_left[1] + upper_left[2], lower_right[0] + lower_right[1] + lower_right[2]);
}

}  // namespace
}  // namespace lapar
