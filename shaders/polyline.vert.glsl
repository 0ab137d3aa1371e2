// Polyline vertices tessellated on the CPU (render/polyline_renderer.cpp): position in target
// pixels (OpenCV convention), signed distance across the line and arc length along it.
layout(location = 0) in vec2 a_position;
layout(location = 1) in float a_across;
layout(location = 2) in float a_along;
uniform vec2 u_viewport;

out float v_across;
out float v_along;

void main() {
  v_across = a_across;
  v_along = a_along;
  gl_Position = vec4((a_position + 0.5) / u_viewport * 2.0 - 1.0, 0.0, 1.0);
}
