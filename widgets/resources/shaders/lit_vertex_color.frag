#version 150 core
// The colour lit_vertex_color.vert lit, interpolated.
in vec4 color;
out vec4 fragColor;
void main() { fragColor = color; }
