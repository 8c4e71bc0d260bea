#version 330 core
// Three colour attachments: GL_RGBA16F position, GL_RGBA16F normal, GL_RGBA8 albedo+spec.
layout (location = 0) out vec3 gPosition;
layout (location = 1) out vec3 gNormal;
layout (location = 2) out vec4 gAlbedoSpec;

in vec3 FragPos;
in vec2 TexCoords;
in vec3 Normal;

uniform sampler2D texture_diffuse1;
uniform sampler2D texture_specular1;

void main()
{
    gPosition = FragPos;
    gNormal = normalize(Normal);
    gAlbedoSpec.rgb = texture(texture_diffuse1, TexCoords).rgb;
    // the specular intensity goes in alpha
    gAlbedoSpec.a = texture(texture_specular1, TexCoords).r;
}
