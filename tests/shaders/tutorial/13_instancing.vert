#version 330 core
// Asteroid field: one draw call, the model matrix comes per instance
// (glVertexAttribDivisor(3..6, 1) on the four columns).
layout (location = 0) in vec3 aPos;
layout (location = 1) in vec3 aNormal;
layout (location = 2) in vec2 aTexCoords;
layout (location = 3) in mat4 aInstanceMatrix;

out vec2 TexCoords;
out vec3 Normal;
flat out int InstanceId;

uniform mat4 projection;
uniform mat4 view;

void main()
{
    TexCoords = aTexCoords;
    Normal = mat3(aInstanceMatrix) * aNormal;
    InstanceId = gl_InstanceID;
    gl_Position = projection * view * aInstanceMatrix * vec4(aPos, 1.0);
}
