#version 330 core
// Camera and object transforms shared through uniform buffers, the way
// engines bind one camera block for every program.
layout(std140, column_major) uniform;

uniform Camera
{
    mat4 view;
    mat4 projection;
    vec4 eyePosition;
} camera;

uniform Object
{
    mat4 model;
    mat4 normalMatrix;
};

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 texCoord;

out Block
{
    vec3 worldPosition;
    vec3 worldNormal;
    vec2 uv;
} vertexOut;

void main()
{
    vec4 world = model * vec4(position, 1.0);
    vertexOut.worldPosition = world.xyz;
    vertexOut.worldNormal = mat3(normalMatrix) * normal;
    vertexOut.uv = texCoord;
    gl_Position = camera.projection * camera.view * world;
}
