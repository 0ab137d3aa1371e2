// The export fast path: the untouched video planes are already in the target; this blends the
// premultiplied overlay over them in Y'CbCr with fixed-function blending (ONE, ONE_MINUS_SRC_ALPHA),
// only inside the rectangles the overlay touched. Conversion is linear, so converting the
// premultiplied colour (offset scaled by alpha) and blending equals converting the blend.
// Variant PLANE: 0 Y, 1 U, 2 V.
uniform sampler2D u_overlay;   // premultiplied, full resolution
uniform vec2 u_target_size;    // full-resolution (luma) size
uniform mat4 u_rgb_to_yuv;

out vec4 frag_color;

void main() {
#if PLANE == 0
  vec4 over = texelFetch(u_overlay, ivec2(gl_FragCoord.xy), 0);
  float value = (u_rgb_to_yuv * over).r;
#else
  // The centre of the 2x2 luma block: bilinear filtering averages exactly its four texels.
  vec4 over = texture(u_overlay, gl_FragCoord.xy * 2.0 / u_target_size);
  vec4 yuv = u_rgb_to_yuv * over;
  float value = PLANE == 1 ? yuv.g : yuv.b;
#endif
  frag_color = vec4(value, 0.0, 0.0, over.a);
}
