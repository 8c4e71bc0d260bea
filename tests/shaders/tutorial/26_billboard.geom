#version 330 core
// Expands each particle (a point) into a camera-facing quad.
layout (points) in;
layout (triangle_strip, max_vertices = 4) out;

struct Particle {
    float size;
    vec4 color;
};

in Particle particle[];
in float age[1];

uniform mat4 viewProjection;
uniform vec3 cameraRight;
uniform vec3 cameraUp;

out vec2 uv;
out vec4 tint;

void corner(vec3 center, vec2 offset)
{
    vec3 p = center + (cameraRight * offset.x + cameraUp * offset.y) * particle[0].size;
    gl_Position = viewProjection * vec4(p, 1.0);
    uv = offset * 0.5 + 0.5;
    tint = particle[0].color * (1.0 - age[0]);
    EmitVertex();
}

void main()
{
    vec3 center = gl_in[0].gl_Position.xyz;
    corner(center, vec2(-1.0, -1.0));
    corner(center, vec2( 1.0, -1.0));
    corner(center, vec2(-1.0,  1.0));
    corner(center, vec2( 1.0,  1.0));
    EndPrimitive();
}
