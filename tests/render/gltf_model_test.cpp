// glTF loading (CPU only): geometry normalised for drawing, materials, the node tree,
// animations; and every kind of bad file refused with its file, JSON path and reason.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include <opencv2/imgcodecs.hpp>

#include "media/error.h"
#include "render/models/gltf_model.h"
#include "tests/render/gltf_builder.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;
using test::GltfBuilder;
using ::testing::HasSubstr;

// One animation with one sampler driving one node's property.
nlohmann::json animation(int input, int output, int node, const char* path,
                         const char* interpolation = "LINEAR") {
  nlohmann::json sampler = {{"input", input}, {"output", output}, {"interpolation", interpolation}};
  nlohmann::json channel = {{"sampler", 0}, {"target", {{"node", node}, {"path", path}}}};
  nlohmann::json a;
  a["samplers"] = nlohmann::json::array({sampler});
  a["channels"] = nlohmann::json::array({channel});
  return nlohmann::json::array({a});
}

const std::vector<float> kQuad = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};

ModelAsset load(GltfBuilder& b, const std::string& test) {
  return loadModel(b.writeGltf(test::scratchDir("Gltf." + test)));
}

std::string loadError(GltfBuilder& b, const std::string& name) {
  return test::errorOf([&] { load(b, name); });
}

TEST(GltfModel, IndexedQuadWithMaterial) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2, 0, 2, 3});
  b.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0.5, 0.25, 1}},
                                                     {"metallicFactor", 0.1}}},
                          {"alphaMode", "MASK"}, {"doubleSided", true},
                          {"extensions", {{"KHR_materials_unlit", nlohmann::json::object()}}}}};
  b.primitive()["material"] = 0;
  const ModelAsset m = load(b, "Quad");
  ASSERT_EQ(m.meshes.size(), 1u);
  const ModelPrimitive& p = m.meshes[0].primitives[0];
  EXPECT_EQ(p.vertexCount(), 4u);
  EXPECT_EQ(p.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(p.max, cv::Vec3f(1, 1, 0));
  EXPECT_EQ(m.triangleCount(), 2u);
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_FLOAT_EQ(m.materials[0].base_color[1], 0.5f);
  EXPECT_FLOAT_EQ(m.materials[0].metallic, 0.1f);
  EXPECT_EQ(m.materials[0].alpha_mode, AlphaMode::kMask);
  EXPECT_TRUE(m.materials[0].double_sided);
  EXPECT_TRUE(m.materials[0].unlit);
  EXPECT_EQ(m.roots, std::vector<int>{0});
}

TEST(GltfModel, StripsFansAndLoopsBecomeLists) {
  GltfBuilder strip;
  strip.triangleMesh(kQuad, {0, 1, 3, 2}, 5);
  EXPECT_EQ(load(strip, "Strip").meshes[0].primitives[0].indices,
            (std::vector<uint32_t>{0, 1, 3, 3, 1, 2}))  // the second triangle keeps the winding
      << "triangle strip";
  GltfBuilder fan;
  fan.triangleMesh(kQuad, {}, 6);
  EXPECT_EQ(load(fan, "Fan").meshes[0].primitives[0].indices,
            (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}))
      << "non-indexed fan";
  GltfBuilder loop;
  loop.triangleMesh(kQuad, {}, 2);
  const ModelAsset loop_model = load(loop, "Loop");
  const ModelPrimitive& lines = loop_model.meshes[0].primitives[0];
  EXPECT_EQ(lines.mode, PrimitiveMode::kLines);
  EXPECT_EQ(lines.indices, (std::vector<uint32_t>{0, 1, 1, 2, 2, 3, 3, 0}));
}

TEST(GltfModel, NormalizedTexcoordsSparseValuesAndAGlb) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2});
  b.primitive()["attributes"]["TEXCOORD_0"] =
      b.accessor(std::vector<uint8_t>{0, 0, 255, 0, 255, 255, 0, 255}, "VEC2", 5121, 2, true);
  // Sparse: vertex 2's position replaced by (5, 6, 7).
  const int idx = b.accessor(std::vector<uint16_t>{2, 0}, "SCALAR", 5123, 1);
  const int val = b.floats({5, 6, 7}, "VEC3", 3);
  auto& position = b.json["accessors"][b.primitive()["attributes"]["POSITION"].get<int>()];
  position["sparse"] = {{"count", 1},
                        {"indices", {{"bufferView", b.json["accessors"][idx]["bufferView"]},
                                     {"componentType", 5123}}},
                        {"values", {{"bufferView", b.json["accessors"][val]["bufferView"]}}}};
  const ModelAsset m = parseModel(b.glb(), "quad.glb", {});
  const ModelPrimitive& p = m.meshes[0].primitives[0];
  EXPECT_EQ(p.uv[0][2], cv::Vec2f(1, 1));
  EXPECT_EQ(p.positions[2], cv::Vec3f(5, 6, 7));
  EXPECT_EQ(p.positions[1], cv::Vec3f(1, 0, 0));
}

TEST(GltfModel, ImagesBecomeRgba) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2});
  const fs::path dir = test::scratchDir("Gltf.Image");
  cv::Mat bgr(4, 6, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(cv::imwrite((dir / "grey.png").string(), bgr));
  b.json["images"] = {{{"uri", "grey.png"}}};
  b.json["textures"] = {{{"source", 0}}};
  b.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  b.primitive()["material"] = 0;
  const ModelAsset m = loadModel(b.writeGltf(dir));
  ASSERT_EQ(m.images.size(), 1u);
  EXPECT_EQ(m.images[0].rgba.size(), cv::Size(6, 4));
  EXPECT_EQ(m.images[0].rgba.at<cv::Vec4b>(1, 1), cv::Vec4b(30, 20, 10, 255));
  EXPECT_EQ(m.materials[0].base_color_texture.texture, 0);
}

TEST(GltfModel, NodesSkinsAndAnimations) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2});
  b.json["nodes"] = {{{"mesh", 0}, {"children", {1}}, {"rotation", {0, 0, 2, 0}}},
                     {{"translation", {1, 2, 3}}}};
  const int times = b.floats({0, 1, 2}, "SCALAR", 1);
  const int moves = b.floats({0, 0, 0, 1, 0, 0, 2, 0, 0}, "VEC3", 3);
  b.json["animations"] = animation(times, moves, 1, "translation", "STEP");
  const ModelAsset m = load(b, "Tree");
  ASSERT_EQ(m.nodes.size(), 2u);
  EXPECT_EQ(m.nodes[0].children, std::vector<int>{1});
  EXPECT_EQ(m.nodes[0].rotation, cv::Vec4f(0, 0, 1, 0)) << "normalised";
  EXPECT_EQ(m.nodes[1].translation, cv::Vec3f(1, 2, 3));
  ASSERT_EQ(m.animations.size(), 1u);
  EXPECT_FLOAT_EQ(m.animations[0].duration_s, 2.0f);
  EXPECT_EQ(m.animations[0].channels[0].interpolation, Interpolation::kStep);
  EXPECT_EQ(m.animations[0].channels[0].values.size(), 9u);
}

TEST(GltfModel, FuzzSeedsLoad) {
  // The fuzzer's seeds (data: URIs, a .glb, skins, morph targets, sparse, texture transforms,
  // every primitive mode) must stay valid, or fuzzing starts from refused files.
  const fs::path seeds = test::sourceDir() / "tests" / "fuzz" / "gltf_seeds";
  const ModelAsset skinned = loadModel(seeds / "skinned_animated.gltf");
  EXPECT_EQ(skinned.skins.size(), 1u);
  EXPECT_EQ(skinned.animations[0].channels.size(), 2u);
  EXPECT_EQ(skinned.meshes[0].primitives[0].targets.size(), 1u);
  EXPECT_NEAR(skinned.materials[0].base_color_texture.uv_transform(0, 2), 0.1f, 1e-6f);
  const ModelAsset glb = loadModel(seeds / "skinned_animated.glb");
  EXPECT_EQ(glb.triangleCount(), skinned.triangleCount());
  EXPECT_EQ(loadModel(seeds / "modes.gltf").meshes[0].primitives.size(), 3u);
}

// ---- bad files ----

TEST(GltfModelErrors, IndexOutOfRange) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 9});
  EXPECT_THAT(loadError(b, "BadIndex"),
              HasSubstr("/meshes/0/primitives/0/indices: index 9 but the primitive has 4 vertices"));
}

TEST(GltfModelErrors, AccessorPastItsBufferView) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2});
  b.json["accessors"][0]["count"] = 5;
  EXPECT_THAT(loadError(b, "PastView"), HasSubstr("do not fit in buffer view 0 (48 bytes)"));
}

TEST(GltfModelErrors, BufferViewPastItsBuffer) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2});
  b.json["bufferViews"][0]["byteLength"] = 4000;
  const std::string e = loadError(b, "PastBuffer");
  EXPECT_THAT(e, ::testing::AnyOf(HasSubstr("/bufferViews/0"), HasSubstr("byteLength")))
      << e;
}

TEST(GltfModelErrors, HugeCountIsRefusedBeforeAllocating) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2});
  b.json["accessors"][0]["count"] = 4'000'000'000LL;
  EXPECT_THAT(loadError(b, "Huge"), HasSubstr("/accessors/0/count: 4000000000 elements"));
}

TEST(GltfModelErrors, WrongAttributeType) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2});
  b.json["accessors"][0]["type"] = "VEC2";
  b.json["accessors"][0]["count"] = 6;
  EXPECT_THAT(loadError(b, "Vec2Positions"),
              HasSubstr("/attributes/POSITION: accessor 0 holds VEC2 of float; expected VEC3 of float"));
}

TEST(GltfModelErrors, NonFinitePositions) {
  GltfBuilder b;
  std::vector<float> quad = kQuad;
  quad[4] = std::numeric_limits<float>::quiet_NaN();
  b.triangleMesh(quad, {0, 1, 2});
  EXPECT_THAT(loadError(b, "NaN"), HasSubstr("/accessors/0: element 4 is not a finite number"));
}

TEST(GltfModelErrors, NodeCyclesAndSharedChildren) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2});
  b.json["nodes"] = {{{"mesh", 0}, {"children", {1}}}, {{"children", {0}}}};
  EXPECT_THAT(loadError(b, "Cycle"), HasSubstr("cycle"));
  b.json["nodes"] = {{{"children", {2}}}, {{"children", {2}}}, {{"mesh", 0}}};
  EXPECT_THAT(loadError(b, "TwoParents"), HasSubstr("/nodes/1/children: node 2 has two parents"));
}

TEST(GltfModelErrors, MissingReferences) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2});
  b.primitive()["material"] = 3;
  EXPECT_THAT(loadError(b, "NoMaterial"),
              HasSubstr("/meshes/0/primitives/0/material: material 3 does not exist"));
  GltfBuilder c;
  c.triangleMesh(kQuad, {0, 1, 2});
  c.json["nodes"][0]["mesh"] = 1;
  EXPECT_THAT(loadError(c, "NoMesh"), HasSubstr("/nodes/0/mesh: mesh 1 does not exist"));
}

TEST(GltfModelErrors, UnsupportedRequiredExtensionAndVersion) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2});
  b.json["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  b.json["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  EXPECT_THAT(loadError(b, "Draco"), HasSubstr("/extensionsRequired/0: \"KHR_draco_mesh_compression\""));
  GltfBuilder c;
  c.triangleMesh(kQuad, {0, 1, 2});
  c.json["asset"]["minVersion"] = "2.1";
  EXPECT_THAT(loadError(c, "MinVersion"), HasSubstr("/asset/minVersion"));
}

TEST(GltfModelErrors, ExternalFilesStayInTheModelsFolder) {
  const fs::path outside = test::scratchDir("Gltf.Outside") / "secret.bin";
  test::writeText(outside, std::string(64, 'x'));
  for (const std::string& uri : std::vector<std::string>{outside.string(), "../Gltf.Outside/secret.bin"}) {
    GltfBuilder b;
    b.triangleMesh(kQuad, {0, 1, 2});
    const fs::path file = b.writeGltf(test::scratchDir("Gltf.Escape"));
    nlohmann::json j = nlohmann::json::parse(test::readText(file));
    j["buffers"][0]["uri"] = uri;
    test::writeText(file, j.dump());
    try {
      loadModel(file);
      ADD_FAILURE() << uri << " was read";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("outside the model's folder")) << uri;
    }
  }
}

TEST(GltfModelErrors, MissingBinTruncatedGlbAndNotGltf) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2});
  const fs::path file = b.writeGltf(test::scratchDir("Gltf.NoBin"));
  fs::remove(file.parent_path() / "model.bin");
  EXPECT_THROW(loadModel(file), Error);

  GltfBuilder g;
  g.triangleMesh(kQuad, {0, 1, 2});
  const std::string glb = g.glb();
  for (size_t cut : {size_t{8}, size_t{20}, glb.size() / 2, glb.size() - 4})
    EXPECT_THROW(parseModel(glb.substr(0, cut), "cut.glb", {}), Error) << "cut at " << cut;

  EXPECT_THROW(parseModel("hello, not json", "text.gltf", {}), Error);
  EXPECT_THROW(parseModel("", "empty.gltf", {}), Error);
  EXPECT_THAT(test::errorOf([] { loadModel("/nonexistent/model.gltf"); }),
              HasSubstr("/nonexistent/model.gltf: no such file"));
}

TEST(GltfModelErrors, AnimationCountsMustMatch) {
  GltfBuilder b;
  b.triangleMesh(kQuad, {0, 1, 2});
  const int times = b.floats({0, 1, 2}, "SCALAR", 1);
  const int moves = b.floats({0, 0, 0, 1, 0, 0}, "VEC3", 3);
  b.json["animations"] = animation(times, moves, 0, "translation");
  EXPECT_THAT(loadError(b, "AnimCounts"),
              HasSubstr("/animations/0/samplers/0/output: 6 values for 3 keys of 3"));
}

}  // namespace
}  // namespace lapar
