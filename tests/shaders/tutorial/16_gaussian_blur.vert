#version 330 core
// Ping-pong blur pass: a full-screen triangle built from gl_VertexID, no VBO.
// glDrawArrays(GL_TRIANGLES, 0, 3) with an empty VAO bound.
//
//   id 0 -> (0,0)   id 1 -> (2,0)   id 2 -> (0,2)
//
// The triangle overhangs the screen; the rasteriser clips it to the quad.
out vec2 TexCoords;

uniform vec2 uvScale = vec2(1.0); // for rendering at half resolution

void main()
{
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    TexCoords = p * uvScale;
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
