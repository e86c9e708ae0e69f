#version 150 core
// A headlight (so that whatever the operator looks at is lit) and a fixed sun from above, both
// sides of a face lit alike (open cylinders, and the inside of the cell seen through it).
in vec3 worldPosition;
in vec3 worldNormal;
in vec4 color;
out vec4 fragColor;
uniform vec3 eyePosition;
void main() {
  vec3 toEye = normalize(eyePosition - worldPosition);
  vec3 n = normalize(worldNormal);
  if (dot(n, toEye) < 0.0) n = -n;
  const vec3 toSun = vec3(0.2741, -0.3655, 0.8894);
  float head = max(dot(n, toEye), 0.0);
  float sun = max(dot(n, toSun), 0.0);
  float shine = 0.12 * pow(head, 30.0);
  vec3 lit = color.rgb * (0.4 + 0.3 * sun + 0.45 * head) + vec3(shine);
  fragColor = vec4(min(lit, vec3(1.0)), color.a);
}
