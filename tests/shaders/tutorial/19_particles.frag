#version 150
in vec2 uv;
in float vLife;
out vec4 fragColor;

uniform sampler2D sprite; // the flipbook atlas
uniform vec4 startColor;
uniform vec4 endColor;
uniform int frames = 16; // flipbook frames in a 4x4 atlas

void main()
{
    if (vLife <= 0.0)
        discard;
    // pick a flipbook frame from the age; offset by primitive so particles
    // spawned together do not animate in lockstep (2 triangles per quad)
    int frame = (int((1.0 - vLife) * float(frames)) + gl_PrimitiveID / 2) % frames;
    vec2 cell = vec2(frame % 4, frame / 4) * 0.25;
    vec4 tex = texture(sprite, cell + uv * 0.25);

    vec4 tint = mix(endColor, startColor, vLife);
    fragColor = tex * tint;
    if (fragColor.a < 0.01)
        discard;
}
