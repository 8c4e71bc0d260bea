#version 330 core
// Chapter 1: a textured, vertex-coloured quad.
// Attributes are laid out as position | colour | uv in one interleaved VBO.
layout (location = 0) in vec3 aPos;
layout (location = 1) in vec3 aColor;
layout (location = 2) in vec2 aTexCoord;

out vec3 ourColor;
out vec2 TexCoord;

uniform mat4 transform;

void main()
{
    gl_Position = transform * vec4(aPos, 1.0);
    ourColor = aColor;
    // flip v so the image is upright (stb_image loads top-down)
    TexCoord = vec2(aTexCoord.x, 1.0 - aTexCoord.y);
}
