// A rectangle from four vertices without attributes (GL_TRIANGLE_STRIP, gl_VertexID 0..3).
// Coordinates are GL window pixels of the target (x right, y increasing with memory rows: row 0
// holds the image's top line, so readback needs no flip).
uniform vec4 u_rect;      // x0, y0, x1, y1
uniform vec2 u_viewport;  // target size in pixels

void main() {
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));
  vec2 p = mix(u_rect.xy, u_rect.zw, corner);
  gl_Position = vec4(p / u_viewport * 2.0 - 1.0, 0.0, 1.0);
}
