#version 330 core
// Full-screen quad for the lighting pass.
layout (location = 0) in vec2 aPos;
layout (location = 1) in vec2 aTexCoords;

// screen-space coordinates must not be perspective-corrected
noperspective out vec2 TexCoords;

uniform bool flipY = false; // some render targets are upside down

void main()
{
    TexCoords = aTexCoords;
    if (flipY)
        TexCoords.y = 1.0 - TexCoords.y;
    gl_Position = vec4(aPos, 0.0, 1.0);
}
