#version 150
// Camera-facing particle quads. Each particle is 4 vertices; the CPU
// writes centre, size and age into every vertex.
in vec2 corner;      // (-1,-1) .. (1,1)
in vec3 center;
in float size;
in float life;       // 1 at birth, 0 at death

out vec2 uv;
out float vLife;

uniform mat4 view;
uniform mat4 projection;

void main()
{
    vec3 camRight = vec3(view[0][0], view[1][0], view[2][0]);
    vec3 camUp    = vec3(view[0][1], view[1][1], view[2][1]);
    vec3 worldPos = center + (camRight * corner.x + camUp * corner.y) * size;

    uv = corner * 0.5 + 0.5;
    vLife = life;
    gl_Position = projection * view * vec4(worldPos, 1.0);
}
