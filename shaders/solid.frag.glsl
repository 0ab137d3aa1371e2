// A constant premultiplied colour: the fully covered inside of filled shapes (cheapest path on
// llvmpipe; the soft edges are drawn separately).
uniform vec4 u_color;

out vec4 frag_color;

void main() { frag_color = u_color; }
