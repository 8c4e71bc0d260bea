#version 330 core
layout (location = 0) in vec2 aPos;
layout (location = 1) in vec2 aTexCoords;

out vec2 TexCoords;

// quad placement in NDC: offset and two scales (full screen / picture-in-picture)
uniform vec2 offset, scale[2];
uniform int mode;

void main()
{
    TexCoords = aTexCoords;
    vec2 s = (mode == 0) ? scale[0] : scale[1];
    gl_Position = vec4(aPos * s + offset, 0.0, 1.0);
}
