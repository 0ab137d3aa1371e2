// glTF metallic-roughness shading with one directional light and a sky/ground ambient, written
// premultiplied and gamma-encoded like the video it is composited over.
// Variants: ALPHA_MODE 0 opaque, 1 mask, 2 blend; UNLIT 0/1; HAS_NORMALS 0 (flat, from
// derivatives) / 1; BASE_TEX, MR_TEX, NORMAL_TEX, OCCLUSION_TEX, EMISSIVE_TEX 0/1 (which slots
// have a texture: on llvmpipe every sample and derivative costs, used or not).
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv0;
in vec2 v_uv1;
in vec4 v_color;

uniform sampler2D u_base_tex;       // sRGB-decoded by the texture format
uniform sampler2D u_mr_tex;
uniform sampler2D u_normal_tex;
uniform sampler2D u_occlusion_tex;
uniform sampler2D u_emissive_tex;
uniform mat3 u_uv_transform[5];     // base, metallic-roughness, normal, occlusion, emissive
uniform vec4 u_uv_set;              // 0 or 1 per slot: base, mr, normal, occlusion
uniform float u_emissive_uv_set;
uniform vec4 u_base_color;
uniform vec3 u_emissive;
uniform vec3 u_metal_rough_normal;  // metallic, roughness, normal scale
uniform float u_occlusion_strength;
uniform float u_alpha_cutoff;
uniform vec3 u_light_dir;           // towards the light, camera frame
uniform vec3 u_light_color;
uniform vec3 u_sky;
uniform vec3 u_ground;
uniform float u_double_sided;
uniform float u_opacity;            // the item's fade

out vec4 frag_color;

const float kPi = 3.14159265;

vec2 slotUv(int slot, float set) {
  vec2 uv = mix(v_uv0, v_uv1, set);
  return (u_uv_transform[slot] * vec3(uv, 1.0)).xy;
}

vec3 surfaceNormal() {
#if HAS_NORMALS
  vec3 n = normalize(v_normal);
#else
  vec3 n = normalize(cross(dFdx(v_position), dFdy(v_position)));
#endif
#if NORMAL_TEX
  // Cotangent frame from screen derivatives: normal maps need no TANGENT attribute.
  vec2 normal_uv = slotUv(2, u_uv_set.z);
  vec3 dp_dx = dFdx(v_position), dp_dy = dFdy(v_position);
  vec2 duv_dx = dFdx(normal_uv), duv_dy = dFdy(normal_uv);
  vec3 t = dp_dx * duv_dy.y - dp_dy * duv_dx.y;
  vec3 b = dp_dy * duv_dx.x - dp_dx * duv_dy.x;
  float scale = inversesqrt(max(max(dot(t, t), dot(b, b)), 1e-20));
  vec3 m = texture(u_normal_tex, normal_uv).xyz * 2.0 - 1.0;
  m.xy *= u_metal_rough_normal.z;
  n = normalize(mat3(t * scale, b * scale, n) * m);
#endif
  // The camera looks along +z: a surface facing it has n.z < 0.
  if (u_double_sided > 0.5 && dot(n, v_position) > 0.0) n = -n;
  return n;
}

// sRGB encoding from square roots (within ~0.5/255 of the exact curve; pow is slow on llvmpipe).
vec3 encodeSrgb(vec3 x) {
  vec3 s1 = sqrt(x), s2 = sqrt(s1), s3 = sqrt(s2);
  return 0.662002687 * s1 + 0.684122060 * s2 - 0.323583601 * s3 - 0.0225411470 * x;
}

void main() {
  vec4 base = u_base_color * v_color;
#if BASE_TEX
  base *= texture(u_base_tex, slotUv(0, u_uv_set.x));
#endif
#if ALPHA_MODE == 1
  if (base.a < u_alpha_cutoff) discard;
  base.a = 1.0;
#elif ALPHA_MODE == 0
  base.a = 1.0;
#endif
#if UNLIT
  vec3 color = base.rgb;
#else
#if MR_TEX
  vec4 mr = texture(u_mr_tex, slotUv(1, u_uv_set.y));
#else
  vec4 mr = vec4(1.0);
#endif
  float metallic = clamp(u_metal_rough_normal.x * mr.b, 0.0, 1.0);
  float roughness = clamp(u_metal_rough_normal.y * mr.g, 0.04, 1.0);
  vec3 n = surfaceNormal();
  vec3 v = normalize(-v_position);
  vec3 l = normalize(u_light_dir);
  vec3 h = normalize(l + v);
  float n_l = max(dot(n, l), 0.0), n_v = max(dot(n, v), 1e-4), n_h = max(dot(n, h), 0.0);
  vec3 f0 = mix(vec3(0.04), base.rgb, metallic);
  vec3 fresnel = f0 + (1.0 - f0) * pow(1.0 - max(dot(h, v), 0.0), 5.0);
  float a2 = roughness * roughness * roughness * roughness;
  float d = a2 / (kPi * pow(n_h * n_h * (a2 - 1.0) + 1.0, 2.0));
  float k = (roughness + 1.0) * (roughness + 1.0) / 8.0;
  float g = n_l / (n_l * (1.0 - k) + k) * n_v / (n_v * (1.0 - k) + k);
  vec3 specular = fresnel * d * g / max(4.0 * n_l * n_v, 1e-4);
  vec3 diffuse = (1.0 - fresnel) * (1.0 - metallic) * base.rgb / kPi;
#if OCCLUSION_TEX
  float occlusion = mix(1.0, texture(u_occlusion_tex, slotUv(3, u_uv_set.w)).r, u_occlusion_strength);
#else
  float occlusion = 1.0;
#endif
  // Sky above (camera y is down), ground below.
  vec3 ambient = mix(u_ground, u_sky, clamp(0.5 - 0.5 * n.y, 0.0, 1.0));
  vec3 color = (diffuse + specular) * u_light_color * n_l * kPi +
               ambient * base.rgb * mix(1.0, 0.5, metallic) * occlusion;
#if EMISSIVE_TEX
  color += u_emissive * texture(u_emissive_tex, slotUv(4, u_emissive_uv_set)).rgb;
#else
  color += u_emissive;
#endif
#endif
  frag_color = vec4(encodeSrgb(clamp(color, 0.0, 1.0)) * base.a, base.a) * u_opacity;
}
