#pragma once
// Setting a program's uniforms by name from OpenCV types (matrices are row-major in OpenCV and
// sent transposed). The program must be in use.

#include <opencv2/core/matx.hpp>

#include "render/gl/gl_objects.h"

namespace lapar {

inline void setUniform(const gl::Program& p, const char* name, int v) {
  glUniform1i(p.uniform(name), v);
}
inline void setUniform(const gl::Program& p, const char* name, float v) {
  glUniform1f(p.uniform(name), v);
}
inline void setUniform(const gl::Program& p, const char* name, cv::Vec2f v) {
  glUniform2f(p.uniform(name), v[0], v[1]);
}
inline void setUniform(const gl::Program& p, const char* name, cv::Vec3f v) {
  glUniform3f(p.uniform(name), v[0], v[1], v[2]);
}
inline void setUniform(const gl::Program& p, const char* name, cv::Vec4f v) {
  glUniform4f(p.uniform(name), v[0], v[1], v[2], v[3]);
}
inline void setUniform(const gl::Program& p, const char* name, const cv::Matx33f& m) {
  glUniformMatrix3fv(p.uniform(name), 1, GL_TRUE, m.val);
}
inline void setUniform(const gl::Program& p, const char* name, const cv::Matx44f& m) {
  glUniformMatrix4fv(p.uniform(name), 1, GL_TRUE, m.val);
}

}  // namespace lapar
