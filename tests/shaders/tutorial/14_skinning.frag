#version 330 core
out vec4 FragColor;

in vec2 TexCoords;
in vec3 Normal;

uniform sampler2D texture_diffuse1;
uniform vec3 lightDir;
uniform vec3 lightColor = vec3(1.0);
uniform vec3 skyColor = vec3(0.35, 0.4, 0.5);
uniform vec3 groundColor = vec3(0.2, 0.15, 0.1);

void main()
{
    vec3 n = normalize(Normal);
    float ndl = max(dot(n, -normalize(lightDir)), 0.0);
    // hemisphere ambient: sky above, bounced ground light below
    vec3 ambient = mix(groundColor, skyColor, n.y * 0.5 + 0.5);

    vec4 albedo = texture(texture_diffuse1, TexCoords);
    if (albedo.a < 0.1)
        discard; // alpha-tested hair cards
    FragColor = vec4(albedo.rgb * (ambient + lightColor * ndl), albedo.a);
}
