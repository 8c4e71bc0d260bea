#version 330 core
// Framebuffer post-processing: 3x3 convolution kernels.
#define EFFECT_SHARPEN
#define LUMA(c) dot((c), vec3(0.2126, 0.7152, 0.0722))

out vec4 FragColor;
in vec2 TexCoords;

uniform sampler2D screenTexture;
uniform float vignette = 0.35;

const float offset = 1.0 / 300.0;

void main()
{
    vec2 offsets[9] = vec2[](
        vec2(-offset,  offset), vec2(0.0,  offset), vec2(offset,  offset),
        vec2(-offset,  0.0),    vec2(0.0,  0.0),    vec2(offset,  0.0),
        vec2(-offset, -offset), vec2(0.0, -offset), vec2(offset, -offset)
    );

#ifdef EFFECT_SHARPEN
    float kernel[9] = float[](
        -1.0, -1.0, -1.0,
        -1.0,  9.0, -1.0,
        -1.0, -1.0, -1.0
    );
#else
    // blur
    float kernel[9] = float[](
        1.0 / 16.0, 2.0 / 16.0, 1.0 / 16.0,
        2.0 / 16.0, 4.0 / 16.0, 2.0 / 16.0,
        1.0 / 16.0, 2.0 / 16.0, 1.0 / 16.0
    );
#endif

    // edge detection runs alongside for the outline overlay
    float a[3], b[3];
    vec3 col = vec3(0.0);
    for (int i = 0; i < 9; i++)
    {
        vec3 s = vec3(texture(screenTexture, TexCoords.st + offsets[i]));
        col += s * kernel[i];
        if (i / 3 == 1) a[i - 3] = LUMA(s);
        if (i % 3 == 1) b[i / 3] = LUMA(s);
    }
    float edge = abs(a[0] - a[2]) + abs(b[0] - b[2]);

    // vignette from the window position
    vec2 res = vec2(textureSize(screenTexture, 0));
    vec2 uv = gl_FragCoord.xy / res - 0.5;
    col *= 1.0 - vignette * dot(uv, uv) * 2.0;

    FragColor = vec4(mix(col, vec3(0.0), clamp(edge * 2.0, 0.0, 0.5)), 1.0);
}
