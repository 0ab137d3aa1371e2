// Anti-aliased line body, butt ends and dashes, from the interpolated distances.
in float v_across;
in float v_along;
uniform vec4 u_color;        // premultiplied
uniform float u_half_width;  // at least 0.5; thinner lines fade through u_color's alpha
uniform float u_length;      // total arc length; < 0 for closed lines (no ends)
uniform vec3 u_dash;         // dash length, gap length, offset; dash 0 = solid

out vec4 frag_color;

void main() {
  float coverage = clamp(u_half_width + 0.5 - abs(v_across), 0.0, 1.0);
  if (u_length >= 0.0)
    coverage *= clamp(v_along + 0.5, 0.0, 1.0) * clamp(u_length - v_along + 0.5, 0.0, 1.0);
  if (u_dash.x > 0.0) {
    float period = u_dash.x + u_dash.y;
    float t = mod(v_along + u_dash.z, period);
    float inside = t < u_dash.x ? min(t, u_dash.x - t) : -min(t - u_dash.x, period - t);
    coverage *= clamp(inside + 0.5, 0.0, 1.0);
  }
  if (coverage <= 0.0) discard;
  frag_color = u_color * coverage;
}
