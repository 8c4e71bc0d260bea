#version 330 core
// Blinn-Phong with one directional light:
//   ambient + diffuse * (n . l) + specular * (n . normalize(l + v))^shininess
// plus an emissive term. The normal comes from a tangent-space normal map
// through the TBN basis of common.vert.
//
// `lightDir` points FROM the surface TOWARD the light (as in flat.frag).
// Colour maps (diffuse, specular, emissive) are expected in sRGB texture
// formats (GL_SRGB8_ALPHA8), so sampling returns linear values; the normal
// map holds linear data and must not use an sRGB format.

#include "include/color.glsl"
#include "include/shadow.glsl"

in vec3 worldPos;
in mat3 TBN;
in vec2 texCoord;
in vec4 lightSpacePos;

uniform vec3 eyePos;          // @hidden
uniform vec3 lightDir;        // @label("Direction to light") @default(0.3, 1.0, 0.5)
uniform vec3 lightColor;      // @color @label("Light colour") @default(1, 1, 1)

uniform vec3 ambientColor;    // @color @label("Ambient") @default(0.05, 0.05, 0.05)
uniform vec3 diffuseColor;    // @color @label("Diffuse") @default(0.8, 0.8, 0.8)
uniform vec3 specularColor;   // @color @label("Specular") @default(0.5, 0.5, 0.5)
uniform float shininess;      // @range(1, 1024) @log @step(1) @default(32)

uniform sampler2D diffuseMap;  // @label("Diffuse map")
uniform sampler2D specularMap; // @label("Specular map")
uniform sampler2D normalMap;   // @label("Normal map")
uniform sampler2D emissiveMap; // @label("Emissive map")

uniform sampler2DShadow shadowMap; // @hidden
uniform float shadowBiasMin;  // @range(0, 0.01) @step(0.0001) @default(0.001)
uniform float shadowBiasMax;  // @range(0, 0.05) @step(0.0001) @default(0.01)
uniform bool shadowPcf;       // @label("Soft shadow edges (PCF)") @default(1)

out vec4 fragColor;

void main()
{
    // Tangent-space normal in [0, 1] -> [-1, 1] -> world space.
    vec3 tangentNormal = texture(normalMap, texCoord).rgb * 2.0 - 1.0;
    vec3 n = normalize(TBN * tangentNormal);
    vec3 l = normalize(lightDir);
    vec3 v = normalize(eyePos - worldPos);
    vec3 h = normalize(l + v);

    vec3 surface = texture(diffuseMap, texCoord).rgb;
    vec3 specularMask = texture(specularMap, texCoord).rgb;
    vec3 emissive = texture(emissiveMap, texCoord).rgb;

    float nDotL = max(dot(n, l), 0.0);
    // No highlight on faces turned away from the light.
    float spec = nDotL > 0.0 ? pow(max(dot(n, h), 0.0), shininess) : 0.0;

    vec3 ambient = ambientColor * surface;
    vec3 diffuse = diffuseColor * surface * nDotL;
    vec3 specular = specularColor * specularMask * spec;
    // Shadowed surfaces keep only the ambient and emissive terms.
    float shadow = shadowFactor(shadowMap, lightSpacePos, shadowBias(nDotL, shadowBiasMin, shadowBiasMax), shadowPcf);
    vec3 color = ambient + (diffuse + specular) * lightColor * shadow + emissive;

    // Linear -> sRGB once, at the very end.
    fragColor = vec4(linearToSrgb(color), 1.0);
}
