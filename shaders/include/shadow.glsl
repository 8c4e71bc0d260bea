// Shadow mapping for one directional light.
//
// Bias. The origin writes b = b_max (l . n). A depth bias must grow where
// the surface turns away from the light, because there one shadow-map texel
// covers a long slope of depths; so we use the slope-scaled form
//   b = clamp(b_min * tan(theta), b_min, b_max),  cos(theta) = n . l,
// which is b_min facing the light and reaches b_max at grazing angles.
// The origin's (l . n) factor read as written shrinks there instead; its
// intent, a bias bounded by b_max and scaled by the angle, is kept.
//
// Filtering: 3x3 percentage-closer filtering with hardware comparisons
// (sampler2DShadow), so edges are soft by one texel on each side.
#pragma once

float shadowBias(float nDotL, float biasMin, float biasMax)
{
    float c = clamp(nDotL, 1e-3, 1.0);
    float tanTheta = sqrt(1.0 - c * c) / c;
    return clamp(biasMin * tanTheta, biasMin, biasMax);
}

// 1 = lit, 0 = in shadow. Points outside the light's frustum are lit.
// Without `pcf`, one comparison (hard edges).
float shadowFactor(sampler2DShadow shadowMap, vec4 lightSpacePos, float bias, bool pcf)
{
    vec3 p = lightSpacePos.xyz / lightSpacePos.w * 0.5 + 0.5;
    if (p.z > 1.0 || any(lessThan(p.xy, vec2(0.0))) || any(greaterThan(p.xy, vec2(1.0)))) {
        return 1.0;
    }
    if (!pcf) {
        return texture(shadowMap, vec3(p.xy, p.z - bias));
    }
    vec2 texel = 1.0 / vec2(textureSize(shadowMap, 0));
    float lit = 0.0;
    for (int y = -1; y <= 1; ++y) {
        for (int x = -1; x <= 1; ++x) {
            lit += texture(shadowMap, vec3(p.xy + vec2(float(x), float(y)) * texel, p.z - bias));
        }
    }
    return lit / 9.0;
}
