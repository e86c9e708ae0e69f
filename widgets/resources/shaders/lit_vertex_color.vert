#version 150 core
// Shapes of the 3D view batched into one mesh: positions and normals already in {B}, each
// vertex with its colour and alpha. Lit per vertex (a headlight, so that whatever the operator
// looks at is lit, and a fixed sun from above): on llvmpipe the pixels are the cost, and the
// members are too thin on screen to show the difference.
in vec3 vertexPosition;
in vec3 vertexNormal;
in vec4 vertexColor;
out vec4 color;
uniform mat4 modelViewProjection;
uniform vec3 eyePosition;
void main() {
  vec3 toEye = normalize(eyePosition - vertexPosition);
  vec3 n = normalize(vertexNormal);
  const vec3 toSun = vec3(0.2741, -0.3655, 0.8894);
  float head = max(dot(n, toEye), 0.0);
  float sun = max(dot(n, toSun), 0.0);
  float shine = 0.12 * pow(head, 30.0);
  color = vec4(min(vertexColor.rgb * (0.4 + 0.3 * sun + 0.45 * head) + vec3(shine), vec3(1.0)),
               vertexColor.a);
  gl_Position = modelViewProjection * vec4(vertexPosition, 1.0);
}
