// Equirectangular environment maps.
//
// Convention (shared with scene::env on the CPU): a direction d maps to
//   u = 0.5 + atan(d.x, -d.z) / (2 pi),  v = 0.5 + asin(d.y) / pi,
// so v = 1 is straight up (+Y) and u = 0.5 looks toward -Z. Row 0 of the
// texture is v = 0 (the ground), as GL stores it.
#pragma once

#include "constants.glsl"

vec2 equirectUv(vec3 d)
{
    vec3 n = normalize(d);
    return vec2(0.5 + atan(n.x, -n.z) / (2.0 * PI), 0.5 + asin(clamp(n.y, -1.0, 1.0)) / PI);
}

// An explicit level of detail: the u seam of an equirect map would break
// the derivatives that implicit mip selection uses.
vec3 sampleEnv(sampler2D envMap, vec3 d, float lod)
{
    return textureLod(envMap, equirectUv(d), lod).rgb;
}

// The number of mip levels below level 0 of a square-ish texture.
float envMaxLod(sampler2D envMap)
{
    ivec2 size = textureSize(envMap, 0);
    return floor(log2(float(max(size.x, size.y))));
}
