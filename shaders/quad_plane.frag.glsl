// The export fast path for opaque video pictures: one plane of an I420 quad drawn straight into
// the same plane of the output (no trip through RGB and the overlay layer), projective-correct
// and anti-aliased like quad.frag.glsl, blended with (ONE, ONE_MINUS_SRC_ALPHA).
// Variants: PLANE 0 Y, 1 U, 2 V; CONVERT 1 when the picture's colour tags differ from the
// output's (then all three planes are read and converted).
uniform mat3 u_pixel_to_unit;  // luma pixel (OpenCV convention) -> unit square, homogeneous
uniform vec4 u_source_uv;
uniform sampler2D u_tex0;
uniform sampler2D u_tex1;
uniform sampler2D u_tex2;
uniform mat4 u_convert;        // picture Y'CbCr -> output Y'CbCr (CONVERT only)

out vec4 frag_color;

void main() {
#if PLANE == 0
  vec2 p = gl_FragCoord.xy - 0.5;
#else
  vec2 p = gl_FragCoord.xy * 2.0 - 0.5;  // the chroma sample's centre in luma pixels
#endif
  vec3 q = u_pixel_to_unit * vec3(p, 1.0);
  vec2 unit = q.xy / max(q.z, 1e-6);
  vec2 uv = u_source_uv.xy + unit * u_source_uv.zw;
  vec2 dx = dFdx(uv), dy = dFdy(uv);
#if CONVERT
  vec4 yuv = vec4(textureGrad(u_tex0, uv, dx, dy).r, textureGrad(u_tex1, uv, dx, dy).r,
                  textureGrad(u_tex2, uv, dx, dy).r, 1.0);
  float value = (u_convert * yuv)[PLANE];
#elif PLANE == 0
  float value = textureGrad(u_tex0, uv, dx, dy).r;
#elif PLANE == 1
  float value = textureGrad(u_tex1, uv, dx, dy).r;
#else
  float value = textureGrad(u_tex2, uv, dx, dy).r;
#endif
  vec2 per_pixel = vec2(length(vec2(dFdx(unit.x), dFdy(unit.x))),
                        length(vec2(dFdx(unit.y), dFdy(unit.y))));
  vec2 inside = min(unit, 1.0 - unit) / max(per_pixel, vec2(1e-9));
  float coverage = clamp(min(inside.x, inside.y) + 0.5, 0.0, 1.0);
  if (q.z <= 1e-6 || coverage <= 0.0) discard;
  frag_color = vec4(value * coverage, 0.0, 0.0, coverage);
}
