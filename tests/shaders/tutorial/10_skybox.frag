#version 330
out vec4 FragColor;

in vec3 TexCoords;

uniform samplerCube skybox;
uniform float lod = 0.0;        // > 0 to show a blurred (prefiltered) mip
uniform vec3 fogColor = vec3(0.5, 0.6, 0.7);
uniform float fogHeight = 0.15; // fade the sky into the fog near the horizon
uniform float exposure = 1.0;

void main()
{
    vec3 dir = normalize(TexCoords);
    vec3 sky = textureLod(skybox, dir, lod).rgb * exposure;

    // 0 at the horizon, 1 at fogHeight and above
    float t = clamp(dir.y / fogHeight, 0.0, 1.0);
    vec3 color = mix(fogColor, sky, t * t * (3.0 - 2.0 * t));

    FragColor = vec4(color, 1.0);
}
