#version 330 core
// Skeletal animation: up to four bone influences per vertex.
// boneIds is uploaded with glVertexAttribIPointer; -1 marks an unused slot.
const int MAX_BONES = 64;
const int MAX_BONE_INFLUENCE = 4;

layout (location = 0) in vec3 pos;
layout (location = 1) in vec3 norm;
layout (location = 2) in vec2 tex;
layout (location = 5) in ivec4 boneIds;
layout (location = 6) in vec4 weights;

uniform mat4 projection;
uniform mat4 view;
uniform mat4 model;
uniform mat4 bones[MAX_BONES];

out vec2 TexCoords;
out vec3 Normal;

void main()
{
    vec4 totalPosition = vec4(0.0);
    vec3 totalNormal = vec3(0.0);
    for (int i = 0; i < MAX_BONE_INFLUENCE; i++)
    {
        if (boneIds[i] == -1)
            continue;
        if (boneIds[i] >= MAX_BONES)
        {
            // bad data: fall back to the bind pose
            totalPosition = vec4(pos, 1.0);
            totalNormal = norm;
            break;
        }
        vec4 localPosition = bones[boneIds[i]] * vec4(pos, 1.0);
        totalPosition += localPosition * weights[i];
        totalNormal += mat3(bones[boneIds[i]]) * norm * weights[i];
    }

    mat4 viewModel = view * model;
    gl_Position = projection * viewModel * totalPosition;
    TexCoords = tex;
    Normal = mat3(model) * totalNormal;
}
