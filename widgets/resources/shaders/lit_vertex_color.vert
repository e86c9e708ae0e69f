#version 150 core
// Shapes of the 3D view batched into one mesh: positions and normals already in {B}, each
// vertex with its colour and alpha.
in vec3 vertexPosition;
in vec3 vertexNormal;
in vec4 vertexColor;
out vec3 worldPosition;
out vec3 worldNormal;
out vec4 color;
uniform mat4 modelViewProjection;
void main() {
  worldPosition = vertexPosition;
  worldNormal = vertexNormal;
  color = vertexColor;
  gl_Position = modelViewProjection * vec4(vertexPosition, 1.0);
}
