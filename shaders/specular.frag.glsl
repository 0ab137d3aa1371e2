// The plate layer over the box floor, with wet-surface highlights: a broad sheen where the
// plate faces the light at the lens, and glints from a mask fixed to the plate that light up
// near that direction.
uniform sampler2D u_plate;       // premultiplied plate layer
uniform sampler2D u_glints;      // glint mask over the plate (0..1 uv)
uniform vec2 u_size;
uniform vec4 u_camera;           // fx, fy, cx, cy (OpenCV convention)
uniform float u_render_scale;    // the layer was drawn for focal length / u_render_scale
uniform vec3 u_floor;
uniform float u_strength;
uniform mat3 u_frame_to_plate;   // undistorted pixel -> plate uv, homogeneous
uniform vec3 u_plate_normal;     // camera frame, towards the camera

out vec4 frag_color;

void main() {
  vec4 plate = textureLod(u_plate, gl_FragCoord.xy / u_size, 0.0);
  // This pixel of the drawn layer in the real camera's undistorted pixels.
  vec2 p = u_camera.zw + (gl_FragCoord.xy - 0.5 - u_camera.zw) * u_render_scale;
  vec3 h = u_frame_to_plate * vec3(p, 1.0);
  vec2 uv = h.xy / max(h.z, 1e-6);
  float spot = h.z > 0.0 ? textureLod(u_glints, uv, 0.0).r : 0.0;
  vec3 ray = normalize(vec3((p - u_camera.zw) / u_camera.xy, 1.0));
  float facing = max(dot(-ray, u_plate_normal), 0.0);
  float f2 = facing * facing, f4 = f2 * f2, f8 = f4 * f4;
  float light = 0.10 * pow(facing, 80.0) + spot * 0.85 * f8 * f2;
  vec3 color = plate.rgb + (1.0 - plate.a) * u_floor + plate.a * u_strength * light *
               vec3(1.0, 0.97, 0.95);
  frag_color = vec4(color, 1.0);
}
