// glTF meshes in the camera's frame (OpenCV axes: x right, y down, z forward), projected with
// the output's intrinsics. Variant SKINNED: four joint influences per vertex.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv0;
layout(location = 3) in vec2 a_uv1;
layout(location = 4) in vec4 a_color;
layout(location = 5) in vec4 a_joints;
layout(location = 6) in vec4 a_weights;

uniform mat4 u_model_to_camera;  // node world transform and pose
uniform mat3 u_normal_matrix;
uniform mat4 u_projection;       // camera -> clip
#if SKINNED
const int kMaxJoints = 64;
uniform mat4 u_joints[kMaxJoints];
#endif

out vec3 v_position;  // camera frame
out vec3 v_normal;
out vec2 v_uv0;
out vec2 v_uv1;
out vec4 v_color;

void main() {
  vec4 position = vec4(a_position, 1.0);
  vec3 normal = a_normal;
#if SKINNED
  mat4 skin = a_weights.x * u_joints[int(a_joints.x)] + a_weights.y * u_joints[int(a_joints.y)] +
              a_weights.z * u_joints[int(a_joints.z)] + a_weights.w * u_joints[int(a_joints.w)];
  position = skin * position;
  normal = mat3(skin) * normal;
#endif
  vec4 camera = u_model_to_camera * position;
  v_position = camera.xyz;
  v_normal = u_normal_matrix * normal;
  v_uv0 = a_uv0;
  v_uv1 = a_uv1;
  v_color = a_color;
  gl_Position = u_projection * camera;
}
