// The synthetic scene as rendered (compositor + endoscope look) against a reviewed golden frame,
// so changes to the scene, the compositor or the look show up as image differences.
#include <gtest/gtest.h>

#include <epoxy/gl.h>

#include <opencv2/core.hpp>

#include "app/synth/endoscope_look.h"
#include "app/synth/synth_scene.h"
#include "render/compositor/compositor.h"
#include "render/gl/gl_context.h"
#include "tests/support/golden_image.h"

namespace lapar {
namespace {

TEST(SynthRender, FrameMatchesGolden) {
  auto context = createHeadlessContext();
  SynthOptions o;
  o.width = 320;
  o.height = 180;
  o.motion = CameraMotion::kDiagonal;
  o.distortion_k1 = -0.08;
  const SynthScene scene(o);
  CompositorOptions co;
  co.width = o.width;
  co.height = o.height;
  co.letterbox = {0.09f, 0.08f, 0.08f, 1};
  Compositor compositor(co);
  EndoscopeLookParams lp;
  lp.camera_matrix = scene.cameraMatrix();
  lp.distortion_k1 = o.distortion_k1;
  lp.render_scale = scene.renderScale();
  lp.floor = co.letterbox;
  lp.glint_mask = makeGlintMask(scene.plate(), o.seed);
  EndoscopeLook look(o.width, o.height, lp);

  const int64_t frame = 45;
  const std::vector<double> times = scene.exposureTimes(frame);
  look.beginExposures(static_cast<int>(times.size()));
  for (const double t : times) {
    const SceneSample s = scene.sample(t);
    compositor.beginFrame(cv::Size(o.width, o.height));
    compositor.draw(scene.plateDrawList(s));
    PlateView view;
    view.frame_to_plate_uv = scene.plateUvToFrame(s.camera).inv();
    view.plate_normal_camera = s.camera.rotation * cv::Vec3d(0, 0, -1);
    const gl::Texture& wet = look.addSpecular(compositor.overlay(), view);
    compositor.beginFrame(wet);
    compositor.draw(scene.toolDrawList(s));
    look.addExposure(wet, compositor.overlay());
  }
  const gl::Texture& result = look.finish(frame);
  // Read the final texture through the compositor's RGBA path.
  compositor.beginFrame(result);
  compositor.composeRgba();
  EXPECT_TRUE(test::matchesGolden("synth_frame", compositor.readRgba(), {4, 0.003}));
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

}  // namespace
}  // namespace lapar
