// The composite of the video background and the overlay layer, written either as RGBA or as
// one plane of I420 (u_mode). The background is fitted into the target with its aspect ratio
// kept; outside it the letterbox colour shows.
uniform int u_mode;              // 0 RGBA, 1 Y plane, 2 U plane, 3 V plane
uniform int u_background_kind;   // 0 none, 1 I420 planes, 2 RGB texture
uniform sampler2D u_bg0;
uniform sampler2D u_bg1;
uniform sampler2D u_bg2;
uniform sampler2D u_overlay;     // premultiplied, target-sized
uniform bool u_use_overlay;
uniform vec2 u_target_size;      // full-resolution target (luma) size
uniform vec4 u_fit;              // background in target pixels: x0, y0, x1, y1 (GL window coords)
uniform vec4 u_letterbox;        // opaque colour outside the background
uniform mat4 u_yuv_to_rgb;
uniform mat4 u_rgb_to_yuv;

out vec4 frag_color;

vec3 background(vec2 p) {
  vec2 uv = (p - u_fit.xy) / (u_fit.zw - u_fit.xy);
  if (u_background_kind == 0 || any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))))
    return u_letterbox.rgb;
  if (u_background_kind == 2) return texture(u_bg0, uv).rgb;
  vec4 yuv = vec4(texture(u_bg0, uv).r, texture(u_bg1, uv).r, texture(u_bg2, uv).r, 1.0);
  return clamp((u_yuv_to_rgb * yuv).rgb, 0.0, 1.0);
}

vec3 composite(vec2 p) {
  if (!u_use_overlay) return background(p);
  vec4 over = texture(u_overlay, p / u_target_size);
  return over.rgb + (1.0 - over.a) * background(p);
}

void main() {
  if (u_mode == 0) {
    frag_color = vec4(composite(gl_FragCoord.xy), 1.0);
  } else if (u_mode == 1) {
    frag_color = vec4((u_rgb_to_yuv * vec4(composite(gl_FragCoord.xy), 1.0)).r, 0.0, 0.0, 1.0);
  } else {
    // One chroma sample per 2x2 luma block: the mean of the block's four composites.
    vec2 c = gl_FragCoord.xy * 2.0;
    vec3 rgb = 0.25 * (composite(c + vec2(-0.5, -0.5)) + composite(c + vec2(0.5, -0.5)) +
                       composite(c + vec2(-0.5, 0.5)) + composite(c + vec2(0.5, 0.5)));
    vec4 yuv = u_rgb_to_yuv * vec4(rgb, 1.0);
    frag_color = vec4(u_mode == 2 ? yuv.g : yuv.b, 0.0, 0.0, 1.0);
  }
}
