#version 330 core
// The scene drawn into the water's reflection texture: everything below
// the water plane is clipped away (glEnable(GL_CLIP_DISTANCE0)).
layout (location = 0) in vec3 position;
layout (location = 1) in vec3 normal;

uniform mat4 transformationMatrix;
uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform vec4 plane;

out vec3 surfaceNormal;

void main()
{
    vec4 worldPosition = transformationMatrix * vec4(position, 1.0);
    gl_ClipDistance[0] = dot(worldPosition, plane);
    surfaceNormal = (transformationMatrix * vec4(normal, 0.0)).xyz;
    gl_Position = projectionMatrix * viewMatrix * worldPosition;
}
