// Glyph coverage from the single-channel atlas, tinted by the vertex colour.
in vec2 v_uv;
in vec4 v_color;  // premultiplied
uniform sampler2D u_atlas;

out vec4 frag_color;

// No discard for empty texels: blending zero is a no-op, and a branch-free shader is cheaper.
void main() { frag_color = v_color * texture(u_atlas, v_uv).r; }
