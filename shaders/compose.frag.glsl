// The composite of the video background and the overlay layer, written either as RGBA or as
// one plane of I420. The background is fitted into the target with its aspect ratio kept;
// outside it the letterbox colour shows.
// Variants (compile-time, see shader_library.h):
//   MODE        0 RGBA, 1 Y plane, 2 U plane, 3 V plane
//   BACKGROUND  0 none, 1 I420 planes, 2 RGB texture
//   OVERLAY     1 blend the overlay layer over the background, 0 background only
uniform sampler2D u_bg0;
uniform sampler2D u_bg1;
uniform sampler2D u_bg2;
uniform sampler2D u_overlay;     // premultiplied, target-sized
uniform vec2 u_target_size;      // full-resolution target (luma) size
uniform vec4 u_fit;              // background in target pixels: x0, y0, x1, y1 (GL window coords)
uniform vec4 u_letterbox;        // opaque colour outside the background
uniform mat4 u_yuv_to_rgb;
uniform mat4 u_rgb_to_yuv;

out vec4 frag_color;

// Sampling uses explicit LOD 0 and no early returns: llvmpipe takes a much slower path for
// implicit-derivative lookups in non-uniform control flow.
vec3 background(vec2 p) {
#if BACKGROUND == 0
  return u_letterbox.rgb;
#else
  vec2 uv = (p - u_fit.xy) / (u_fit.zw - u_fit.xy);
  bool inside = all(greaterThanEqual(uv, vec2(0.0))) && all(lessThanEqual(uv, vec2(1.0)));
#if BACKGROUND == 2
  vec3 rgb = textureLod(u_bg0, uv, 0.0).rgb;
#else
  vec4 yuv = vec4(textureLod(u_bg0, uv, 0.0).r, textureLod(u_bg1, uv, 0.0).r,
                  textureLod(u_bg2, uv, 0.0).r, 1.0);
  vec3 rgb = clamp((u_yuv_to_rgb * yuv).rgb, 0.0, 1.0);
#endif
  return inside ? rgb : u_letterbox.rgb;
#endif
}

vec3 composite(vec2 p) {
#if OVERLAY
  vec4 over = textureLod(u_overlay, p / u_target_size, 0.0);
  return over.rgb + (1.0 - over.a) * background(p);
#else
  return background(p);
#endif
}

void main() {
#if MODE == 0
  frag_color = vec4(composite(gl_FragCoord.xy), 1.0);
#elif MODE == 1
  frag_color = vec4((u_rgb_to_yuv * vec4(composite(gl_FragCoord.xy), 1.0)).r, 0.0, 0.0, 1.0);
#else
  // One chroma sample per 2x2 luma block, taken at the block's centre: bilinear filtering there
  // averages the block's four texels of same-size inputs in one lookup.
  vec4 yuv = u_rgb_to_yuv * vec4(composite(gl_FragCoord.xy * 2.0), 1.0);
  frag_color = vec4(MODE == 2 ? yuv.g : yuv.b, 0.0, 0.0, 1.0);
#endif
}
