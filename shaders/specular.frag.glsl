// Wet-surface highlights on the plate picture: a broad sheen where the plate faces the light at
// the lens, and sparse glints fixed to the plate that light up near that direction.
uniform sampler2D u_plate;
uniform vec2 u_size;
uniform vec4 u_camera;           // fx, fy, cx, cy (OpenCV convention)
uniform float u_strength;
uniform mat3 u_frame_to_plate;   // undistorted pixel -> plate millimetres, homogeneous
uniform vec3 u_plate_normal;     // camera frame, towards the camera
uniform uint u_seed;

out vec4 frag_color;

uint hash(uint x) {
  x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
  return x;
}
float random01(uvec3 v) { return float(hash(v.x ^ hash(v.y ^ hash(v.z)))) / 4294967295.0; }

// One candidate spot per 1.5 mm cell, about a fifth of them present.
float glints(vec2 plate_mm) {
  vec2 cell = floor(plate_mm / 1.5);
  float total = 0.0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      vec2 c = cell + vec2(dx, dy);
      uvec3 key = uvec3(uvec2(ivec2(c) + 100000), u_seed);
      if (random01(key) > 0.22) continue;
      vec2 centre = (c + vec2(random01(key + 1u), random01(key + 2u))) * 1.5;
      float radius = 0.15 + 0.35 * random01(key + 3u);
      total += smoothstep(radius, radius * 0.3, length(plate_mm - centre));
    }
  }
  return min(total, 1.0);
}

void main() {
  vec2 p = gl_FragCoord.xy - 0.5;
  vec3 color = texture(u_plate, gl_FragCoord.xy / u_size).rgb;
  vec3 ray = normalize(vec3((p - u_camera.zw) / u_camera.xy, 1.0));
  float facing = max(dot(-ray, u_plate_normal), 0.0);
  vec3 h = u_frame_to_plate * vec3(p, 1.0);
  float spot = h.z > 0.0 ? glints(h.xy / h.z) : 0.0;
  float light = 0.10 * pow(facing, 80.0) + spot * 0.85 * pow(facing, 10.0);
  frag_color = vec4(color + u_strength * light * vec3(1.0, 0.97, 0.95), 1.0);
}
