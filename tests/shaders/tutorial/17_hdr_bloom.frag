#version 330
// Final composite: HDR scene + blurred bright pass, exposure tone mapping, gamma.
out vec4 FragColor;

in vec2 TexCoords;

uniform sampler2D scene;
uniform sampler2D bloomBlur;
uniform bool bloom = true;
uniform float exposure = 1.0;
uniform float gamma = 2.2;
uniform int tonemapper = 1; // 0 Reinhard, 1 exposure, 2 ACES (Narkowicz fit)

vec3 acesFilm(vec3 x)
{
    const float a = 2.51;
    const float b = 0.03;
    const float c = 2.43;
    const float d = 0.59;
    const float e = 0.14;
    return clamp((x * (a * x + b)) / (x * (c * x + d) + e), 0.0, 1.0);
}

void main()
{
    vec3 hdrColor = texture(scene, TexCoords).rgb;
    if (bloom)
        hdrColor += texture(bloomBlur, TexCoords).rgb; // additive blending

    vec3 mapped;
    if (tonemapper == 0)
        mapped = hdrColor / (hdrColor + vec3(1.0));
    else if (tonemapper == 1)
        mapped = vec3(1.0) - exp(-hdrColor * exposure);
    else
        mapped = acesFilm(hdrColor * exposure);

    mapped = pow(mapped, vec3(1.0 / gamma));
    FragColor = vec4(mapped, 1.0);
}
