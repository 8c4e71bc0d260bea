#version 140
// Glyph quads from a FreeType atlas: xy = screen position, zw = atlas uv.
// Six vertices per character, streamed with GL_DYNAMIC_DRAW.
in vec4 vertex;
out vec2 TexCoords;

uniform mat4 projection;  // orthographic, in pixels
uniform vec2 shadowOffset; // drop-shadow pass shifts the whole string
uniform float textScale = 1.0;

void main()
{
    vec2 pos = vertex.xy * textScale + shadowOffset;
    // snap to whole pixels so glyphs stay crisp
    pos = floor(pos + 0.5);
    gl_Position = projection * vec4(pos, 0.0, 1.0);
    TexCoords = vertex.zw;
}
