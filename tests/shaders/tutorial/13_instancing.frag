#version 330 core
out vec4 FragColor;

in vec2 TexCoords;
in vec3 Normal;
flat in int InstanceId;

uniform sampler2D sampler; // the rock texture, unit 0
uniform vec3 sunDir = vec3(0.3, 1.0, 0.2);

// a small palette so neighbouring rocks differ slightly
const vec3 tints[4] = vec3[4](
    vec3(1.0, 0.95, 0.9),
    vec3(0.9, 0.9, 1.0),
    vec3(1.0, 1.0, 1.0),
    vec3(0.85, 0.8, 0.75)
);

void main()
{
    vec3 tint = tints[InstanceId % 4];
    float diff = max(dot(normalize(Normal), normalize(sunDir)), 0.0);
    vec3 base = texture(sampler, TexCoords).rgb * tint;
    FragColor = vec4(base * (0.15 + 0.85 * diff), 1.0);
}
