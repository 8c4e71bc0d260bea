#version 330 core
// Draws each vertex's normal as a short line (a debug view).
layout (triangles) in;
layout (line_strip, max_vertices = 6) out;

in VS_OUT {
    vec3 normal;
    vec2 texCoords;
} gs_in[];

flat in int vertexId[];

uniform mat4 projection;
uniform float magnitude = 0.2;

out vec3 lineColor;

void emitNormal(int index)
{
    gl_Position = projection * gl_in[index].gl_Position;
    lineColor = vec3(gs_in[index].texCoords, float(vertexId[index] % 2));
    EmitVertex();
    gl_Position = projection * (gl_in[index].gl_Position + vec4(gs_in[index].normal, 0.0) * magnitude);
    EmitVertex();
    EndPrimitive();
}

void main()
{
    for (int i = 0; i < 3; ++i)
        emitNormal(i);
}
