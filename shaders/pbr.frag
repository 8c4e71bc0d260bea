#version 330 core
// Metallic-roughness PBR with one directional light (Cook-Torrance):
//   Lo = (kd * albedo / pi + D F G / (4 (n.v)(n.l))) * radiance * (n.l) * shadow
//   kd = (1 - F)(1 - metallic),  F0 = mix(0.04, albedo, metallic)
// plus the environment: its reflection, weighted by Fresnel (this is what
// makes metals look like metals), and its light on the diffuse part, both
// scaled by ambient occlusion. The environment term is an approximation
// (one lookup per lobe, blurrier mips for rougher surfaces), not a
// pre-integrated split sum.
//
// `lightDir` points FROM the surface TOWARD the light (as in flat.frag).

#include "include/brdf.glsl"
#include "include/color.glsl"
#include "include/env.glsl"
#include "include/shadow.glsl"

in vec3 worldPos;
in mat3 TBN;
in vec2 texCoord;
in vec4 lightSpacePos;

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

uniform sampler2D envMap;     // @label("Environment")
uniform float envIntensity;   // @range(0, 4) @step(0.01) @default(1) @label("Environment intensity")

uniform sampler2DShadow shadowMap; // @hidden
uniform float shadowBiasMin;  // @range(0, 0.01) @step(0.0001) @default(0.001)
uniform float shadowBiasMax;  // @range(0, 0.05) @step(0.0001) @default(0.01)
uniform bool shadowPcf;       // @label("Soft shadow edges (PCF)") @default(1)

out vec4 fragColor;

void main()
{
    vec3 n = normalize(TBN[2]);
    vec3 v = normalize(eyePos - worldPos);
    vec3 l = normalize(lightDir);
    float nDotL = max(dot(n, l), 0.0);
    float nDotV = max(dot(n, v), 0.0);

    float shadow = shadowFactor(shadowMap, lightSpacePos, shadowBias(nDotL, shadowBiasMin, shadowBiasMax), shadowPcf);
    vec3 radiance = lightColor * lightIntensity;
    vec3 direct = cookTorrance(n, v, l, albedo, metallic, roughness) * radiance * shadow;

    float occlusion = ao * texture(aoMap, texCoord).r;
    vec3 f0 = mix(vec3(0.04), albedo, metallic);
    vec3 fEnv = fresnelSchlickRoughness(nDotV, f0, roughness);
    float maxLod = envMaxLod(envMap);
    vec3 reflected = sampleEnv(envMap, reflect(-v, n), roughness * maxLod) * fEnv;
    vec3 irradiance = sampleEnv(envMap, n, maxLod) * (vec3(1.0) - fEnv) * (1.0 - metallic) * albedo;
    vec3 environment = (reflected + irradiance) * envIntensity * occlusion;

    vec3 ambient = vec3(ambientLevel) * albedo * occlusion;
    vec3 color = ambient + direct + environment;

    // Linear -> sRGB once, at the very end.
    fragColor = vec4(linearToSrgb(color), 1.0);
}
