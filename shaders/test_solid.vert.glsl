// A fixed full-viewport-ish triangle from gl_VertexID (no vertex buffers): the shader library's
// smoke test. Covers the lower-left half of the viewport in NDC.
void main() {
  const vec2 kCorners[3] = vec2[3](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0));
  gl_Position = vec4(kCorners[gl_VertexID], 0.0, 1.0);
}
