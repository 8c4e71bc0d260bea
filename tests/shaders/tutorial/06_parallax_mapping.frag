#version 330 core
#extension GL_ARB_separate_shader_objects : enable

layout (location = 0) in vec3 vFragPos;
layout (location = 1) in vec2 vTexCoords;
layout (location = 2) in mat3 vTBN;

layout (location = 0) out vec4 FragColor;

uniform sampler2D uDiffuse;
uniform sampler2D uNormal;
uniform sampler2D uDepth;
uniform float uHeightScale = 0.1;
uniform vec3 uViewPos;
uniform vec3 uLightPos;

const float minLayers = 8.0;
const float maxLayers = 32.0;

vec2 ParallaxMapping(vec2 texCoords, vec3 viewDir)
{
    float numLayers = mix(maxLayers, minLayers, abs(dot(vec3(0.0, 0.0, 1.0), viewDir)));
    float layerDepth = 1.0 / numLayers;
    float currentLayerDepth = 0.0;
    vec2 deltaTexCoords = viewDir.xy / viewDir.z * uHeightScale / numLayers;

    vec2 currentTexCoords = texCoords;
    float currentDepthMapValue = texture(uDepth, currentTexCoords).r;
    while (currentLayerDepth < currentDepthMapValue)
    {
        currentTexCoords -= deltaTexCoords;
        currentDepthMapValue = texture(uDepth, currentTexCoords).r;
        currentLayerDepth += layerDepth;
    }

    // interpolate between the last two layers
    vec2 prevTexCoords = currentTexCoords + deltaTexCoords;
    float afterDepth = currentDepthMapValue - currentLayerDepth;
    float beforeDepth = texture(uDepth, prevTexCoords).r - currentLayerDepth + layerDepth;
    float weight = afterDepth / (afterDepth - beforeDepth);
    return mix(currentTexCoords, prevTexCoords, weight);
}

void main()
{
    mat3 toTangent = transpose(vTBN);
    vec3 viewDir = normalize(toTangent * (uViewPos - vFragPos));
    vec2 uv = ParallaxMapping(vTexCoords, viewDir);
    if (uv.x > 1.0 || uv.y > 1.0 || uv.x < 0.0 || uv.y < 0.0)
        discard;

    vec3 n = normalize(texture(uNormal, uv).rgb * 2.0 - 1.0);
    vec3 l = normalize(toTangent * (uLightPos - vFragPos));
    vec3 color = texture(uDiffuse, uv).rgb;
    float diff = max(dot(l, n), 0.0);
    FragColor = vec4(color * (0.1 + diff), 1.0);
}
