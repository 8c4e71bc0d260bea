#version 330 core
// Lighting maps: diffuse + specular textures on a cube.
// The normal attribute sits at location 1 and the position is left to the
// linker on purpose (the mesh loader queries glGetAttribLocation("aPos")).
layout (location = 1) in vec3 aNormal;
in vec3 aPos;
layout (location = 2) in vec2 aTexCoords;

out VS_OUT {
    vec3 FragPos;
    vec3 Normal;
    vec2 TexCoords;
} vs_out;

uniform mat4 model;
uniform mat4 view;
uniform mat4 projection;

void main()
{
    vs_out.FragPos = vec3(model * vec4(aPos, 1.0));
    // normal matrix: inverse transpose of the upper 3x3 (non-uniform scale safe)
    vs_out.Normal = mat3(transpose(inverse(model))) * aNormal;
    vs_out.TexCoords = aTexCoords;

    gl_Position = projection * view * vec4(vs_out.FragPos, 1.0);
}
