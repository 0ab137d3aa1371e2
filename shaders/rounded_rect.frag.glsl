// A filled rectangle with rounded corners (text backgrounds, HUD panels), anti-aliased from its
// signed distance.
uniform vec4 u_box;       // x0, y0, x1, y1 in target pixels (OpenCV convention)
uniform float u_radius;
uniform vec4 u_color;     // premultiplied

out vec4 frag_color;

void main() {
  vec2 p = gl_FragCoord.xy - 0.5;
  vec2 centre = 0.5 * (u_box.xy + u_box.zw);
  vec2 half_size = 0.5 * (u_box.zw - u_box.xy);
  vec2 d = abs(p - centre) - half_size + u_radius;
  float distance = length(max(d, 0.0)) + min(max(d.x, d.y), 0.0) - u_radius;
  float coverage = clamp(0.5 - distance, 0.0, 1.0);
  if (coverage <= 0.0) discard;
  frag_color = u_color * coverage;
}
