#version 330 core
// SSAO pass: a screen quad. With USE_VERTEX_ID the quad comes from
// gl_VertexID and no vertex buffer is needed.
#define USE_VERTEX_ID

#ifndef USE_VERTEX_ID
layout (location = 0) in vec3 aPos;
layout (location = 1) in vec2 aTexCoords;
#endif

out vec2 TexCoords;

void main()
{
#ifdef USE_VERTEX_ID
    // triangle strip: (0,0) (1,0) (0,1) (1,1)
    vec2 uv = vec2(gl_VertexID & 1, (gl_VertexID >> 1) & 1);
    TexCoords = uv;
    gl_Position = vec4(uv * 2.0 - 1.0, 0.0, 1.0);
#else
    TexCoords = aTexCoords;
    gl_Position = vec4(aPos, 1.0);
#endif
}
