#version 330
layout (location = 0) in vec3 aPos;

out vec3 TexCoords;

uniform mat4 projection;
uniform mat4 view;

void main()
{
    TexCoords = aPos;
    // strip the translation so the sky stays at infinity
    vec4 pos = projection * mat4(mat3(view)) * vec4(aPos, 1.0);
    // z = w: after the divide the depth is 1.0, drawn with GL_LEQUAL
    gl_Position = pos.xyww;
}
