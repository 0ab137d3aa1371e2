// Cost of drawing a glTF model on the current GL driver (llvmpipe here; LP_NUM_THREADS=0 for
// single-threaded CPU cost): a 100k-triangle textured, lit sphere (a generated model, as the
// tests use) over a 1080p frame, depth-tested, ending with glFinish. Target: <= 8 ms per frame.
//   LP_NUM_THREADS=0 ./build/bench/model_bench
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include <epoxy/gl.h>
#include <opencv2/core.hpp>

#include "render/gl/gl_context.h"
#include "render/gl/gl_objects.h"
#include "render/models/gltf_pose.h"
#include "render/models/model_renderer.h"

namespace lapar {
namespace {

const cv::Size kSize(1920, 1080);

GlContext& context() {
  static std::unique_ptr<GlContext> c = createHeadlessContext();
  return *c;
}

// rings x segments x 2 triangles, radius 40 at `distance` (at 150: a third of the frame height).
std::shared_ptr<ModelAsset> sphere(int rings, int segments, float distance = 150) {
  auto asset = std::make_shared<ModelAsset>();
  ModelPrimitive p;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segments; ++s) {
      const float th = static_cast<float>(CV_PI * r / rings), ph = static_cast<float>(2 * CV_PI * s / segments);
      const cv::Vec3f n(std::sin(th) * std::cos(ph), -std::cos(th), std::sin(th) * std::sin(ph));
      p.positions.push_back(40 * n + cv::Vec3f(0, 0, distance));
      p.normals.push_back(n);
      p.uv[0].push_back({static_cast<float>(s) / segments, static_cast<float>(r) / rings});
    }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const uint32_t a = r * (segments + 1) + s, b = a + segments + 1;
      p.indices.insert(p.indices.end(), {a, a + 1, b, a + 1, b + 1, b});
    }
  p.material = 0;
  p.min = {-40, -40, distance - 40};
  p.max = {40, 40, distance + 40};
  ModelImage image;
  image.rgba.create(1024, 1024, CV_8UC4);
  cv::randu(image.rgba, 0, 255);
  asset->images.push_back(image);
  asset->textures.push_back({0, true, true});
  ModelMaterial m;
  m.base_color_texture.texture = 0;
  m.metallic = 0.2f;
  m.roughness = 0.5f;
  asset->materials.push_back(m);
  asset->meshes.push_back({"sphere", {p}, {}});
  ModelNode node;
  node.mesh = 0;
  asset->nodes.push_back(node);
  asset->roots = {0};
  return asset;
}

// A bound 1080p colour + depth target, as the compositor's overlay layer is with a model.
struct Target1080p {
  gl::Texture color = gl::Texture::create2D(GL_RGBA8, kSize.width, kSize.height);
  gl::Framebuffer fbo = gl::Framebuffer::createWithColor(color);
  gl::Renderbuffer depth = gl::Renderbuffer::create(GL_DEPTH24_STENCIL8, kSize.width, kSize.height);
  Target1080p() {
    fbo.attachDepth(depth);
    fbo.bind();
    glViewport(0, 0, kSize.width, kSize.height);
  }
};

void BM_Model1080p(benchmark::State& state) {
  context().makeCurrent();
  const auto asset = sphere(static_cast<int>(state.range(0)), 2 * static_cast<int>(state.range(0)),
                            static_cast<float>(state.range(1)));
  GpuModel model(asset);
  ModelRenderer renderer;
  const Target1080p target;
  ModelCamera camera;
  camera.camera_matrix = intrinsicsFromFov(kSize, 70);
  camera.image_size = kSize;
  const ModelPose pose = poseModel(*asset, -1, 0);
  for (auto _ : state) {
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    renderer.draw(model, pose, cv::Matx44f::eye(), camera);
    glFinish();
  }
  state.counters["triangles"] = static_cast<double>(asset->triangleCount());
}
// Args: rings (158 x 316 x 2 = 99.9k triangles, 50: 10k), distance in mm (150: radius 365 px,
// ~420k px covered; 600: 91 px, ~26k px; 2400: 23 px, ~1.6k px). Setup against fill: the cost
// per triangle is the slope over rings at a far distance, per pixel the slope over distance.
BENCHMARK(BM_Model1080p)
    ->Args({158, 150})
    ->Args({50, 150})
    ->Args({158, 600})
    ->Args({50, 600})
    ->Args({158, 2400})
    ->Args({50, 2400})
    ->Unit(benchmark::kMillisecond);

// What every frame pays before any triangle: clearing 1080p colour + depth, and glFinish.
void BM_Clear1080p(benchmark::State& state) {
  context().makeCurrent();
  const Target1080p target;
  for (auto _ : state) {
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glFinish();
  }
}
BENCHMARK(BM_Clear1080p)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lapar
