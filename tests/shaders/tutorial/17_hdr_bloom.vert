#version 330
// Composite pass quad (two triangles, NDC positions, uv in [0,1]).
layout (location = 0) in vec3 aPos;
layout (location = 1) in vec2 aTexCoords;

out vec2 TexCoords;

// slight lens-style zoom for the bloom texture is done here so the
// fragment stage stays a pure tonemapper
uniform float zoom = 1.0;

void main()
{
    TexCoords = (aTexCoords - 0.5) / zoom + 0.5;
    gl_Position = vec4(aPos, 1.0);
}
