#version 330 core
in TerrainData {
    vec3 worldPos;
    vec3 normal;
    vec2 uv;
    float viewDepth;
    flat int biome;
} fs_in;

out vec4 FragColor;

// grass, rock, snow
uniform sampler2D textures[3];
uniform vec3 sunDirection;
uniform vec3 fogColor = vec3(0.6, 0.7, 0.8);
uniform float fogDensity = 0.0035;

void main()
{
    vec3 n = normalize(fs_in.normal);
    // slope blend: steep faces are rock whatever the biome
    float slope = 1.0 - n.y;
    vec3 grass = texture(textures[0], fs_in.uv).rgb;
    vec3 rock  = texture(textures[1], fs_in.uv).rgb;
    vec3 snow  = texture(textures[2], fs_in.uv).rgb;

    vec3 ground = (fs_in.biome == 2) ? snow : grass;
    if (fs_in.biome == 1)
        ground = mix(grass, rock, 0.5);
    vec3 albedo = mix(ground, rock, smoothstep(0.3, 0.6, slope));

    float diff = max(dot(n, normalize(-sunDirection)), 0.0);
    vec3 color = albedo * (0.25 + 0.75 * diff);

    // exponential-squared fog
    float fog = exp(-pow(fogDensity * fs_in.viewDepth, 2.0));
    FragColor = vec4(mix(fogColor, color, clamp(fog, 0.0, 1.0)), 1.0);
}
