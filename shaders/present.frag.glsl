// Shows a composed frame in a window: fitted with its aspect ratio, flipped because the default
// framebuffer's row 0 is the bottom of the window.
uniform sampler2D u_frame;
uniform vec4 u_fit;        // frame in window pixels: x0, y0, x1, y1 (y measured from the top)
uniform vec2 u_window;     // window framebuffer size
uniform vec4 u_letterbox;

out vec4 frag_color;

void main() {
  vec2 p = vec2(gl_FragCoord.x, u_window.y - gl_FragCoord.y);
  vec2 uv = (p - u_fit.xy) / (u_fit.zw - u_fit.xy);
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))))
    frag_color = u_letterbox;
  else
    frag_color = vec4(texture(u_frame, uv).rgb, 1.0);
}
