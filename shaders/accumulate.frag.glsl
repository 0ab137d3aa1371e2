// Adds one exposure into the motion-blur accumulator (additive blending does the sum).
uniform sampler2D u_picture;
uniform vec2 u_size;
uniform float u_weight;

out vec4 frag_color;

void main() {
  frag_color = texture(u_picture, gl_FragCoord.xy / u_size) * u_weight;
}
