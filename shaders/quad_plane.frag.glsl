// The export fast path for opaque video pictures: one plane of an I420 quad drawn straight into
// the same plane of the output (no trip through RGB and the overlay layer), projective-correct
// and anti-aliased like quad.frag.glsl, blended with (ONE, ONE_MINUS_SRC_ALPHA).
// Variants: PLANE 0 Y, 1 U, 2 V; CONVERT 1 when the picture's colour tags differ from the
// output's (then the planes the output value depends on are read and converted); MIPMAPS 1 when
// the picture is drawn smaller than it is (else level 0 is sampled directly, which is cheaper).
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
#if MIPMAPS
  vec2 dx = dFdx(uv), dy = dFdy(uv);
#define SAMPLE(t) textureGrad(t, uv, dx, dy).r
#else
#define SAMPLE(t) textureLod(t, uv, 0.0).r
#endif
#if CONVERT && PLANE == 0
  float value = (u_convert * vec4(SAMPLE(u_tex0), SAMPLE(u_tex1), SAMPLE(u_tex2), 1.0)).x;
#elif CONVERT
  // Output chroma never depends on Y' (greys stay grey in every matrix and range): two reads.
  float value = (u_convert * vec4(0.0, SAMPLE(u_tex1), SAMPLE(u_tex2), 1.0))[PLANE];
#elif PLANE == 0
  float value = SAMPLE(u_tex0);
#elif PLANE == 1
  float value = SAMPLE(u_tex1);
#else
  float value = SAMPLE(u_tex2);
#endif
  vec2 per_pixel = vec2(length(vec2(dFdx(unit.x), dFdy(unit.x))),
                        length(vec2(dFdx(unit.y), dFdy(unit.y))));
  vec2 inside = min(unit, 1.0 - unit) / max(per_pixel, vec2(1e-9));
  float coverage = clamp(min(inside.x, inside.y) + 0.5, 0.0, 1.0);
  if (q.z <= 1e-6 || coverage <= 0.0) discard;
  frag_color = vec4(value * coverage, 0.0, 0.0, coverage);
}
