#version 150 core
// Lines of the 3D view (floor grid, path of {P}): each vertex carries its colour, unlit.
in vec3 vertexPosition;
in vec3 vertexColor;
out vec3 color;
uniform mat4 modelViewProjection;
void main() {
  color = vertexColor;
  gl_Position = modelViewProjection * vec4(vertexPosition, 1.0);
}
