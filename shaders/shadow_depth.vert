#version 330 core
// Depth pass of shadow mapping: the scene as the light's orthographic
// camera sees it. Only depth is written.

layout(location = 0) in vec3 position;

uniform mat4 worldTransform;       // @hidden
uniform mat4 lightCameraTransform; // @hidden

void main()
{
    gl_Position = lightCameraTransform * worldTransform * vec4(position, 1.0);
}
