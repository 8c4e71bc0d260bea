#version 330 core
// Parallax occlusion mapping. The engine binds stages separately, so the
// varyings carry explicit locations (ARB_separate_shader_objects).
#extension GL_ARB_separate_shader_objects : enable

layout (location = 0) in vec3 aPos;
layout (location = 1) in vec3 aNormal;
layout (location = 2) in vec2 aTexCoords;
layout (location = 3) in vec4 aTangent; // w = handedness

layout (location = 0) out vec3 vFragPos;
layout (location = 1) out vec2 vTexCoords;
layout (location = 2) out mat3 vTBN;    // takes locations 2, 3 and 4

uniform mat4 uModel;
uniform mat4 uView;
uniform mat4 uProjection;

void main()
{
    vec3 T = normalize(mat3(uModel) * aTangent.xyz);
    vec3 N = normalize(mat3(uModel) * aNormal);
    vec3 B = cross(N, T) * aTangent.w;
    vTBN = mat3(T, B, N);

    vFragPos = vec3(uModel * vec4(aPos, 1.0));
    vTexCoords = aTexCoords;
    gl_Position = uProjection * uView * vec4(vFragPos, 1.0);
}
