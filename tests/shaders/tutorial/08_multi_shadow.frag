#version 330 core
#define NUM_SHADOW_LIGHTS 2

struct ShadowLight {
    vec3 position;
    float bias;
    vec3 color;
    sampler2D shadowMap; // plain depth texture, compared by hand
};

in vec3 vWorldPos;
in vec3 vNormal;
in vec4 vLightSpacePos[NUM_SHADOW_LIGHTS];

out vec4 FragColor;

uniform ShadowLight lights[NUM_SHADOW_LIGHTS];
uniform vec3 uAlbedo = vec3(0.8);

float shadowFactor(sampler2D map, vec4 lightSpacePos, float bias)
{
    vec3 p = lightSpacePos.xyz / lightSpacePos.w * 0.5 + 0.5;
    float closest = texture(map, p.xy).r;
    return (p.z - bias > closest) ? 0.0 : 1.0;
}

// GLSL 3.30 only lets sampler arrays be indexed by constant expressions,
// so each light is expanded with a literal index.
#define SHADE_LIGHT(i) \
    { \
        vec3 L = normalize(lights[i].position - vWorldPos); \
        float s = shadowFactor(lights[i].shadowMap, vLightSpacePos[i], lights[i].bias); \
        color += s * max(dot(N, L), 0.0) * lights[i].color * uAlbedo; \
    }

void main()
{
    vec3 N = normalize(vNormal);
    vec3 color = 0.05 * uAlbedo;
    SHADE_LIGHT(0)
    SHADE_LIGHT(1)
    FragColor = vec4(color, 1.0);
}
