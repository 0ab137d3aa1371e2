// Glyph quads: position in target pixels (OpenCV convention), atlas coordinates and colour.
layout(location = 0) in vec2 a_position;
layout(location = 1) in vec2 a_uv;
layout(location = 2) in vec4 a_color;  // premultiplied
uniform vec2 u_viewport;

out vec2 v_uv;
out vec4 v_color;

void main() {
  v_uv = a_uv;
  v_color = a_color;
  gl_Position = vec4((a_position + 0.5) / u_viewport * 2.0 - 1.0, 0.0, 1.0);
}
