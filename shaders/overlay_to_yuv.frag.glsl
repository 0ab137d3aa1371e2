// The export fast path: the untouched video planes are already in the target; this blends the
// premultiplied overlay over them in Y'CbCr with fixed-function blending (ONE, ONE_MINUS_SRC_ALPHA),
// only inside the rectangles the overlay touched. Conversion is linear, so converting the
// premultiplied colour (offset scaled by alpha) and blending equals converting the blend.
uniform sampler2D u_overlay;   // premultiplied, full resolution
uniform vec2 u_target_size;    // full-resolution (luma) size
uniform int u_plane;           // 0 Y, 1 U, 2 V
uniform mat4 u_rgb_to_yuv;

out vec4 frag_color;

void main() {
  vec4 over;
  if (u_plane == 0) {
    over = texelFetch(u_overlay, ivec2(gl_FragCoord.xy), 0);
  } else {
    // The centre of the 2x2 luma block: bilinear filtering averages exactly its four texels.
    over = texture(u_overlay, gl_FragCoord.xy * 2.0 / u_target_size);
  }
  vec4 yuv = u_rgb_to_yuv * over;
  frag_color = vec4(u_plane == 0 ? yuv.r : (u_plane == 1 ? yuv.g : yuv.b), 0.0, 0.0, over.a);
}
