#version 330 core
// Lambert shading with one directional light, L = sum_i Li (wi . n), tinted
// by the surface's albedo: colour = albedo * Li * max(wi . n, 0). The cosine
// is clamped at 0 so that light from behind adds nothing.
//
// Convention shared by every shipped shader: `lightDir` points FROM the
// surface TOWARD the light (wi above). It need not be unit length.

#include "include/color.glsl"

in vec3 worldPos;
in mat3 TBN;
in vec2 texCoord;

uniform vec3 lightDir;        // @label("Direction to light") @default(0.3, 1.0, 0.5)
uniform vec3 lightColor;      // @color @label("Light colour") @default(1, 1, 1)
uniform float lightIntensity; // @range(0.01, 100) @log @default(1)
uniform vec3 albedo;          // @color @label("Albedo") @default(0.8, 0.8, 0.8)

out vec4 fragColor;

void main()
{
    vec3 n = normalize(TBN[2]);
    vec3 l = normalize(lightDir);
    float nDotL = max(dot(l, n), 0.0);
    vec3 radiance = lightColor * lightIntensity;
    vec3 color = albedo * radiance * nDotL;
    // Linear -> sRGB once, at the very end.
    fragColor = vec4(linearToSrgb(color), 1.0);
}
