#version 330 core
// A full-screen triangle from gl_VertexID alone (no vertex buffer):
// ids 0, 1, 2 give (-1,-1), (3,-1), (-1,3), which cover the screen.

out vec2 ndc;

void main()
{
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0 - 1.0;
    ndc = p;
    gl_Position = vec4(p, 1.0, 1.0);
}
