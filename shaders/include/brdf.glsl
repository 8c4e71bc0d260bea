// Cook-Torrance microfacet terms: GGX normal distribution (D), Smith
// geometry with Schlick-GGX (G) and Schlick's Fresnel approximation (F).
//
// Vectors are unit length, in one space: n the surface normal, v toward the
// eye, l toward the light, h = normalize(v + l). Roughness is perceptual
// roughness in [0, 1]; GGX uses alpha = roughness^2.
#pragma once

#include "constants.glsl"

// Keeps denominators away from zero (grazing angles, roughness 0).
const float BRDF_EPSILON = 1e-4;

// D: Trowbridge-Reitz / GGX.
// D = a^2 / (pi * ((n.h)^2 (a^2 - 1) + 1)^2), a = roughness^2.
float distributionGGX(vec3 n, vec3 h, float roughness)
{
    float a = roughness * roughness;
    float a2 = a * a;
    float nDotH = max(dot(n, h), 0.0);
    float denom = nDotH * nDotH * (a2 - 1.0) + 1.0;
    return a2 / max(PI * denom * denom, BRDF_EPSILON);
}

// G1: Schlick-GGX for one direction: (n.x) / ((n.x)(1 - k) + k).
float geometrySchlickGGX(float nDotX, float k)
{
    return nDotX / max(nDotX * (1.0 - k) + k, BRDF_EPSILON);
}

// G: Smith, G1(v) * G1(l), with k = (roughness + 1)^2 / 8 (direct lighting).
float geometrySmith(vec3 n, vec3 v, vec3 l, float roughness)
{
    float r = roughness + 1.0;
    float k = (r * r) / 8.0;
    float nDotV = max(dot(n, v), 0.0);
    float nDotL = max(dot(n, l), 0.0);
    return geometrySchlickGGX(nDotV, k) * geometrySchlickGGX(nDotL, k);
}

// F: Schlick, F = F0 + (1 - F0) (1 - cos(theta))^5, cos(theta) = h.v.
vec3 fresnelSchlick(float cosTheta, vec3 f0)
{
    return f0 + (1.0 - f0) * pow(clamp(1.0 - cosTheta, 0.0, 1.0), 5.0);
}

// F with roughness, for light from the whole environment rather than one
// direction: rough surfaces reflect less at grazing angles (Lagarde).
vec3 fresnelSchlickRoughness(float cosTheta, vec3 f0, float roughness)
{
    vec3 grazing = max(vec3(1.0 - roughness), f0);
    return f0 + (grazing - f0) * pow(clamp(1.0 - cosTheta, 0.0, 1.0), 5.0);
}

// The Cook-Torrance BRDF times n.l for one light:
//   (kd * albedo / pi + D F G / (4 (n.v)(n.l))) (n.l),  kd = (1 - F)(1 - metallic),
// with F0 = mix(0.04, albedo, metallic). Multiply by the light's radiance.
vec3 cookTorrance(vec3 n, vec3 v, vec3 l, vec3 albedo, float metallic, float roughness)
{
    vec3 h = normalize(v + l);
    float nDotV = max(dot(n, v), 0.0);
    float nDotL = max(dot(n, l), 0.0);
    vec3 f0 = mix(vec3(0.04), albedo, metallic);
    float D = distributionGGX(n, h, roughness);
    float G = geometrySmith(n, v, l, roughness);
    vec3 F = fresnelSchlick(max(dot(h, v), 0.0), f0);
    vec3 specular = (D * F * G) / max(4.0 * nDotV * nDotL, BRDF_EPSILON);
    vec3 kd = (vec3(1.0) - F) * (1.0 - metallic);
    return (kd * albedo / PI + specular) * nDotL;
}
