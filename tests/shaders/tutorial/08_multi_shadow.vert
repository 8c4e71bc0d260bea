#version 330 core
// Two shadow-casting spot lights, each with its own light-space matrix.
#define NUM_SHADOW_LIGHTS 2

layout (location = 0) in vec3 aPos;
layout (location = 1) in vec3 aNormal;

out vec3 vWorldPos;
out vec3 vNormal;
out vec4 vLightSpacePos[NUM_SHADOW_LIGHTS];

uniform mat4 uModel;
uniform mat4 uViewProj;
uniform mat4 uLightMatrices[NUM_SHADOW_LIGHTS];

void main()
{
    vec4 world = uModel * vec4(aPos, 1.0);
    vWorldPos = world.xyz;
    vNormal = mat3(uModel) * aNormal;
    for (int i = 0; i < NUM_SHADOW_LIGHTS; ++i)
        vLightSpacePos[i] = uLightMatrices[i] * world;
    gl_Position = uViewProj * world;
}
