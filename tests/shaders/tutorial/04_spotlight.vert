#version 330
// Flashlight demo: a spot light attached to the camera.
layout (location = 0) in vec3 position;
layout (location = 1) in vec3 normal;
layout (location = 2) in vec2 texCoord;

// unnamed block: members are used directly as globals
out VertexData {
    vec3 worldPos;
    vec3 worldNormal;
    vec2 uv;
};

uniform mat4 u_model;
uniform mat4 u_viewProj;

void main()
{
    vec4 wp = u_model * vec4(position, 1.0);
    worldPos = wp.xyz;
    worldNormal = mat3(u_model) * normal;
    uv = texCoord;
    gl_Position = u_viewProj * wp;
}
