#version 330 core
// Metallic-roughness PBR with one directional light (Cook-Torrance):
//   Lo = (kd * albedo / pi + D F G / (4 (n.v)(n.l))) * radiance * (n.l)
//   kd = (1 - F)(1 - metallic),  F0 = mix(0.04, albedo, metallic)
// plus a small constant ambient term scaled by ambient occlusion.
//
// `lightDir` points FROM the surface TOWARD the light (as in flat.frag).

#include "include/brdf.glsl"
#include "include/color.glsl"

in vec3 worldPos;
in mat3 TBN;
in vec2 texCoord;

uniform vec3 eyePos;          // @hidden
uniform vec3 lightDir;        // @label("Direction to light") @default(0.3, 1.0, 0.5)
uniform vec3 lightColor;      // @color @label("Light colour") @default(1, 1, 1)
uniform float lightIntensity; // @range(0.01, 100) @log @default(3)

uniform vec3 albedo;          // @color @label("Albedo") @default(1, 0.5, 0.2)
uniform float metallic;       // @range(0, 1) @step(0.01) @default(0)
uniform float roughness;      // @range(0, 1) @step(0.01) @default(0.5)
uniform float ao;             // @range(0, 1) @step(0.01) @default(1) @label("Ambient occlusion")
uniform float ambientLevel;   // @range(0, 1) @step(0.001) @default(0.03)
uniform sampler2D aoMap;      // @label("AO map")

out vec4 fragColor;

void main()
{
    vec3 n = normalize(TBN[2]);
    vec3 v = normalize(eyePos - worldPos);
    vec3 l = normalize(lightDir);
    vec3 h = normalize(v + l);

    float nDotV = max(dot(n, v), 0.0);
    float nDotL = max(dot(n, l), 0.0);

    vec3 f0 = mix(vec3(0.04), albedo, metallic);
    float D = distributionGGX(n, h, roughness);
    float G = geometrySmith(n, v, l, roughness);
    vec3 F = fresnelSchlick(max(dot(h, v), 0.0), f0);

    vec3 specular = (D * F * G) / max(4.0 * nDotV * nDotL, BRDF_EPSILON);
    vec3 kd = (vec3(1.0) - F) * (1.0 - metallic);
    vec3 radiance = lightColor * lightIntensity;
    vec3 direct = (kd * albedo / PI + specular) * radiance * nDotL;

    float occlusion = ao * texture(aoMap, texCoord).r;
    vec3 ambient = vec3(ambientLevel) * albedo * occlusion;
    vec3 color = ambient + direct;

    // Linear -> sRGB once, at the very end.
    fragColor = vec4(linearToSrgb(color), 1.0);
}
