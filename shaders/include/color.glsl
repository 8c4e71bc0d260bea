// Colour-space helpers shared by the shipped fragment shaders.
//
// All lighting is computed in linear RGB. The default framebuffer is assumed
// to be a plain (non-sRGB) 8-bit one, so each shader encodes its final colour
// exactly once, here, with the piecewise sRGB transfer curve (IEC 61966-2-1).
// If GL_FRAMEBUFFER_SRGB is enabled on an sRGB-capable target, this encode
// must be removed, or colours come out encoded twice (too bright).
#pragma once

// Linear RGB in [0, 1] -> sRGB-encoded RGB, per channel.
vec3 linearToSrgb(vec3 linearColor)
{
    vec3 c = clamp(linearColor, 0.0, 1.0);
    vec3 low = c * 12.92;
    vec3 high = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(high, low, lessThanEqual(c, vec3(0.0031308)));
}
