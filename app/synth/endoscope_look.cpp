#include "app/synth/endoscope_look.h"

#include "media/error.h"
#include "render/gl/gl_check.h"
#include "render/gl/shader_library.h"

namespace lapar {
namespace {

gl::Texture makeTarget(GLenum format, int w, int h) {
  gl::Texture t = gl::Texture::create2D(format, w, h);
  t.setFilter(GL_LINEAR, GL_LINEAR);
  t.setWrap(GL_CLAMP_TO_EDGE, GL_CLAMP_TO_EDGE);
  return t;
}

}  // namespace

struct EndoscopeLook::Impl {
  int width = 0, height = 0;
  EndoscopeLookParams params;
  gl::VertexArray vao;
  gl::Program specular, accumulate, look;
  gl::Texture glints, wet, sum, result;
  gl::Framebuffer wet_fbo, sum_fbo, result_fbo;
  int exposures = 1;

  // Binds `fbo`, `program` and the shared uniforms, then draws the full target.
  void drawInto(const gl::Framebuffer& fbo, const gl::Program& program) const;
  void setCamera(const gl::Program& program) const;
};

void EndoscopeLook::Impl::drawInto(const gl::Framebuffer& fbo, const gl::Program& program) const {
  fbo.bind();
  glViewport(0, 0, width, height);
  glUniform4f(program.uniform("u_rect"), 0, 0, static_cast<float>(width),
              static_cast<float>(height));
  glUniform2f(program.uniform("u_viewport"), static_cast<float>(width),
              static_cast<float>(height));
  glUniform2f(program.uniform("u_size"), static_cast<float>(width), static_cast<float>(height));
  vao.bind();
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
}

void EndoscopeLook::Impl::setCamera(const gl::Program& program) const {
  const cv::Matx33d& k = params.camera_matrix;
  glUniform4f(program.uniform("u_camera"), static_cast<float>(k(0, 0)),
              static_cast<float>(k(1, 1)), static_cast<float>(k(0, 2)),
              static_cast<float>(k(1, 2)));
  glUniform1ui(program.uniform("u_seed"), static_cast<GLuint>(params.seed));
  glUniform1f(program.uniform("u_render_scale"), static_cast<float>(params.render_scale));
}

EndoscopeLook::EndoscopeLook(int width, int height, const EndoscopeLookParams& params)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.width = width;
  d.height = height;
  d.params = params;
  d.vao = gl::VertexArray::create();
  d.specular = buildProgram("rect.vert.glsl", "specular.frag.glsl");
  d.accumulate = buildProgram("rect.vert.glsl", "accumulate.frag.glsl");
  d.look = buildProgram("rect.vert.glsl", "endoscope_look.frag.glsl",
                        params.distortion_k1 != 0 ? "#define DISTORT 1\n" : "#define DISTORT 0\n");
  const cv::Mat mask = params.glint_mask.empty() ? cv::Mat(1, 1, CV_8UC1, cv::Scalar(0))
                                                 : params.glint_mask;
  if (mask.type() != CV_8UC1) throw Error("EndoscopeLook: the glint mask must be 8-bit, 1 channel");
  d.glints = makeTarget(GL_R8, mask.cols, mask.rows);
  d.glints.bind(0);
  d.glints.upload(GL_RED, GL_UNSIGNED_BYTE, mask.data, mask.step[0]);
  d.wet = makeTarget(GL_RGBA8, width, height);
  d.wet_fbo = gl::Framebuffer::createWithColor(d.wet);
  // Half floats keep the sum of up to eight exposures free of banding.
  d.sum = makeTarget(GL_RGBA16F, width, height);
  d.sum_fbo = gl::Framebuffer::createWithColor(d.sum);
  d.result = makeTarget(GL_RGBA8, width, height);
  d.result_fbo = gl::Framebuffer::createWithColor(d.result);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  gl::checkGl("EndoscopeLook setup");
}

EndoscopeLook::~EndoscopeLook() = default;

const gl::Texture& EndoscopeLook::addSpecular(const gl::Texture& plate_layer,
                                              const PlateView& view) {
  Impl& d = *impl_;
  const gl::Program& g = d.specular;
  g.use();
  plate_layer.bind(0);
  glUniform1i(g.uniform("u_plate"), 0);
  d.glints.bind(1);
  glUniform1i(g.uniform("u_glints"), 1);
  d.setCamera(g);
  const Color& floor = d.params.floor;
  glUniform3f(g.uniform("u_floor"), floor.r, floor.g, floor.b);
  glUniform1f(g.uniform("u_strength"), static_cast<float>(d.params.specular));
  const cv::Matx33f to_plate(view.frame_to_plate_uv);
  glUniformMatrix3fv(g.uniform("u_frame_to_plate"), 1, GL_TRUE, to_plate.val);
  const cv::Vec3f n(view.plate_normal_camera);
  glUniform3f(g.uniform("u_plate_normal"), n[0], n[1], n[2]);
  d.drawInto(d.wet_fbo, g);
  return d.wet;
}

void EndoscopeLook::beginExposures(int count) {
  Impl& d = *impl_;
  d.exposures = std::max(1, count);
  d.sum_fbo.bind();
  glViewport(0, 0, d.width, d.height);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT);
}

void EndoscopeLook::addExposure(const gl::Texture& picture, const gl::Texture& layer) {
  Impl& d = *impl_;
  d.accumulate.use();
  picture.bind(0);
  glUniform1i(d.accumulate.uniform("u_picture"), 0);
  layer.bind(1);
  glUniform1i(d.accumulate.uniform("u_layer"), 1);
  glUniform1f(d.accumulate.uniform("u_weight"), 1.0f / static_cast<float>(d.exposures));
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE);
  d.drawInto(d.sum_fbo, d.accumulate);
  glDisable(GL_BLEND);
}

const gl::Texture& EndoscopeLook::finish(int64_t frame_index) {
  Impl& d = *impl_;
  const gl::Program& g = d.look;
  g.use();
  d.sum.bind(0);
  glUniform1i(g.uniform("u_scene"), 0);
  d.setCamera(g);
  glUniform1f(g.uniform("u_k1"), static_cast<float>(d.params.distortion_k1));
  glUniform1f(g.uniform("u_vignetting"), static_cast<float>(d.params.vignetting));
  glUniform1f(g.uniform("u_noise"), static_cast<float>(d.params.noise_sigma / 255.0));
  glUniform1ui(g.uniform("u_frame"), static_cast<GLuint>(frame_index));
  d.drawInto(d.result_fbo, g);
  return d.result;
}

}  // namespace lapar
