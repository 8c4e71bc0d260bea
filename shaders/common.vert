#version 330 core
// The common vertex shader: transforms a vertex to world space, clip space
// and the light's clip space (for shadow lookups), and builds the
// tangent-to-world basis used for normal mapping.

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 tangent;
layout(location = 3) in vec3 bitangent;
layout(location = 4) in vec2 uv;

uniform mat4 worldTransform;       // @hidden
uniform mat4 viewProjTransform;    // @hidden
uniform mat4 lightCameraTransform; // @hidden
uniform vec3 eyePos;               // @hidden

out vec3 worldPos;      // world-space position
out mat3 TBN;           // columns: world-space tangent, bitangent, normal
out vec2 texCoord;      // the mesh's uv, passed through
out vec4 lightSpacePos; // clip-space position as the light's camera sees it

void main()
{
    vec4 world = worldTransform * vec4(position, 1.0);
    worldPos = world.xyz;

    // Tangent and bitangent lie in the surface: they move with the world
    // matrix. The normal needs the inverse transpose of its 3x3 part, so
    // that non-uniform scale keeps it perpendicular to the surface.
    mat3 linearPart = mat3(worldTransform);
    mat3 normalMatrix = transpose(inverse(linearPart));
    vec3 n = normalize(normalMatrix * normal);
    vec3 t = normalize(linearPart * tangent);
    vec3 b = normalize(linearPart * bitangent);
    TBN = mat3(t, b, n);

    texCoord = uv;
    lightSpacePos = lightCameraTransform * world;
    gl_Position = viewProjTransform * world;
}
