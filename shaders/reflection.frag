#version 330 core
// Reflections of an equirectangular environment.
//
// mirror = 1: a perfect mirror, colour = env(reflect(-v, n)) * reflectance.
// mirror = 0: a metal: Cook-Torrance for the light plus the environment's
// reflection weighted by Fresnel, blurred with roughness.

#include "include/brdf.glsl"
#include "include/color.glsl"
#include "include/env.glsl"

in vec3 worldPos;
in mat3 TBN;
in vec2 texCoord;

uniform vec3 eyePos;          // @hidden
uniform vec3 lightDir;        // @label("Direction to light") @default(0.3, 1.0, 0.5)
uniform vec3 lightColor;      // @color @label("Light colour") @default(1, 1, 1)
uniform float lightIntensity; // @range(0.01, 100) @log @default(3)

uniform vec3 albedo;          // @color @label("Reflectance / albedo") @default(1, 1, 1)
uniform float metallic;       // @range(0, 1) @step(0.01) @default(1)
uniform float roughness;      // @range(0, 1) @step(0.01) @default(0.2)
uniform bool mirror;          // @label("Perfect mirror") @default(1)

uniform sampler2D envMap;     // @label("Environment")
uniform float envIntensity;   // @range(0, 4) @step(0.01) @default(1) @label("Environment intensity")

out vec4 fragColor;

void main()
{
    vec3 n = normalize(TBN[2]);
    vec3 v = normalize(eyePos - worldPos);
    vec3 r = reflect(-v, n);
    vec3 color;
    if (mirror) {
        color = sampleEnv(envMap, r, 0.0) * envIntensity * albedo;
    } else {
        vec3 l = normalize(lightDir);
        vec3 f0 = mix(vec3(0.04), albedo, metallic);
        vec3 fEnv = fresnelSchlickRoughness(max(dot(n, v), 0.0), f0, roughness);
        vec3 env = sampleEnv(envMap, r, roughness * envMaxLod(envMap)) * envIntensity;
        color = cookTorrance(n, v, l, albedo, metallic, roughness) * lightColor * lightIntensity
              + env * fEnv;
    }
    fragColor = vec4(linearToSrgb(color), 1.0);
}
