#version 140
in vec2 TexCoords;
out vec4 color;

uniform sampler2D text;     // single-channel GL_RED glyph atlas
uniform vec3 textColor;
uniform float outlineWidth; // 0 disables the outline

void main()
{
    float coverage = texture(text, TexCoords).r;
    vec4 sampled = vec4(1.0, 1.0, 1.0, coverage);
    vec4 result = vec4(textColor, 1.0) * sampled;
    if (outlineWidth > 0.0)
    {
        // cheap outline: dilate by sampling a ring around the glyph
        vec2 px = outlineWidth / vec2(textureSize(text, 0));
        float ring = max(max(texture(text, TexCoords + vec2(px.x, 0.0)).r,
                             texture(text, TexCoords - vec2(px.x, 0.0)).r),
                         max(texture(text, TexCoords + vec2(0.0, px.y)).r,
                             texture(text, TexCoords - vec2(0.0, px.y)).r));
        result = mix(vec4(0.0, 0.0, 0.0, ring), result, coverage);
    }
    color = result;
}
