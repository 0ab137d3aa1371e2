// A picture on four arbitrary corners. Each fragment maps back to the unit square through the
// inverse homography, so texturing is projective-correct; edges are anti-aliased from the
// distance to the square's sides in pixels.
// Variants: KIND 0 premultiplied RGBA, 1 I420 planes, 2 opaque RGB; ANTIALIAS 0 or 1.
uniform mat3 u_pixel_to_unit;  // target pixel (OpenCV convention) -> unit square, homogeneous
uniform vec4 u_source_uv;      // x, y, width, height of the shown part of the picture
uniform sampler2D u_tex0;
uniform sampler2D u_tex1;
uniform sampler2D u_tex2;
uniform mat4 u_yuv_to_rgb;
uniform float u_opacity;

out vec4 frag_color;

vec4 samplePicture(vec2 uv, vec2 dx, vec2 dy) {
#if KIND == 1
  vec4 yuv = vec4(textureGrad(u_tex0, uv, dx, dy).r, textureGrad(u_tex1, uv, dx, dy).r,
                  textureGrad(u_tex2, uv, dx, dy).r, 1.0);
  return vec4(clamp((u_yuv_to_rgb * yuv).rgb, 0.0, 1.0), 1.0);
#elif KIND == 2
  return vec4(textureGrad(u_tex0, uv, dx, dy).rgb, 1.0);
#else
  return textureGrad(u_tex0, uv, dx, dy);
#endif
}

void main() {
  vec3 q = u_pixel_to_unit * vec3(gl_FragCoord.xy - 0.5, 1.0);
  // Behind the projection's horizon the mapping folds back: nothing of the quad is there.
  float w = max(q.z, 1e-6);
  vec2 unit = q.xy / w;
  vec2 uv = u_source_uv.xy + unit * u_source_uv.zw;
  vec4 color = samplePicture(uv, dFdx(uv), dFdy(uv));

#if ANTIALIAS
  vec2 per_pixel = vec2(length(vec2(dFdx(unit.x), dFdy(unit.x))),
                        length(vec2(dFdx(unit.y), dFdy(unit.y))));
  vec2 inside = min(unit, 1.0 - unit) / max(per_pixel, vec2(1e-9));
  float coverage = clamp(min(inside.x, inside.y) + 0.5, 0.0, 1.0);
#else
  // Half-open with a little slack, so tiles sharing an edge leave no gap.
  bvec2 lo = greaterThanEqual(unit, vec2(-1e-4));
  bvec2 hi = lessThan(unit, vec2(1.0 + 1e-4));
  float coverage = all(lo) && all(hi) ? 1.0 : 0.0;
#endif
  if (q.z <= 1e-6 || coverage <= 0.0) discard;
  frag_color = color * (coverage * u_opacity);
}
