// One exposure into the motion-blur accumulator: the premultiplied layer over the picture,
// weighted (additive blending does the sum).
uniform sampler2D u_picture;
uniform sampler2D u_layer;
uniform vec2 u_size;
uniform float u_weight;

out vec4 frag_color;

void main() {
  vec2 uv = gl_FragCoord.xy / u_size;
  vec4 layer = textureLod(u_layer, uv, 0.0);
  vec3 color = layer.rgb + (1.0 - layer.a) * textureLod(u_picture, uv, 0.0).rgb;
  frag_color = vec4(color * u_weight, u_weight);
}
