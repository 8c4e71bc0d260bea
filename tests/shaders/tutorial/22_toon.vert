#version 130
// Cel shading for an old GL 3.0 code path. Names such as `sample`, `buffer`,
// `shared` and `patch` only became keywords in later GLSL versions.
in vec3 position;
in vec3 normal;
in vec2 texcoord;

invariant gl_Position;          // the outline pass must match depth exactly
smooth out vec3 vNormal;
invariant centroid out vec2 vUV;
flat out int vBand;
out vec3 patch;                 // world position of this surface patch

uniform mat4 modelViewProj;
uniform mat4 model;
uniform int bands = 4;

void main()
{
    vNormal = mat3(model) * normal;
    vUV = texcoord;
    vBand = bands;
    patch = (model * vec4(position, 1.0)).xyz;
    gl_Position = modelViewProj * vec4(position, 1.0);
}
