// The endoscope's lens and sensor on a clean rendering: radial distortion (each output pixel
// samples the undistorted scene; variant DISTORT), vignetting and sensor noise.
uniform sampler2D u_scene;       // mean of the exposures, undistorted
uniform vec2 u_size;
uniform vec4 u_camera;           // fx, fy, cx, cy (OpenCV convention)
uniform float u_k1;
uniform float u_render_scale;    // the scene was drawn for focal length / u_render_scale
uniform float u_vignetting;
uniform float u_noise;           // sigma in 0..1 units
uniform uint u_seed;
uniform uint u_frame;

out vec4 frag_color;

uint hash(uint x) {
  x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
  return x;
}

// Distorted output pixel -> undistorted pixel (inverts p_d = p_u (1 + k1 r_u^2) by iteration).
vec2 undistort(vec2 p) {
  vec2 n = (p - u_camera.zw) / u_camera.xy;
  vec2 u = n;
  for (int i = 0; i < 5; ++i) u = n / (1.0 + u_k1 * dot(u, u));
  return u * u_camera.xy + u_camera.zw;
}

void main() {
  vec2 p = gl_FragCoord.xy - 0.5;  // OpenCV pixel convention
#if DISTORT
  vec2 q = undistort(p);
#else
  vec2 q = p;
#endif
  vec2 r = u_camera.zw + (q - u_camera.zw) / u_render_scale;
  vec3 color = textureLod(u_scene, (r + 0.5) / u_size, 0.0).rgb;
  vec2 centred = (p - 0.5 * u_size) / (0.5 * length(u_size));
  color *= 1.0 - u_vignetting * pow(clamp(dot(centred, centred), 0.0, 1.0), 1.1);
  // Sensor noise: the sum of four 8-bit uniforms from one hash is close to Gaussian.
  uvec2 ip = uvec2(gl_FragCoord.xy);
  uint h = hash(ip.x ^ hash(ip.y ^ hash(u_frame ^ (u_seed * 747796405u))));
  float n = (float(h & 255u) + float((h >> 8) & 255u) + float((h >> 16) & 255u) +
             float(h >> 24)) / 255.0 - 2.0;  // mean 0, sigma ~0.577
  frag_color = vec4(clamp(color + u_noise * 1.732 * n, 0.0, 1.0), 1.0);
}
