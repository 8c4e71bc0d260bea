#version 130
smooth in vec3 vNormal;
invariant centroid in vec2 vUV;
flat in int vBand;
in vec3 patch;

out vec4 fragColor;

uniform sampler2D diffuseTex;
uniform vec3 lightPos;
uniform vec3 eyePos;

void main()
{
    vec3 n = normalize(vNormal);
    vec3 l = normalize(lightPos - patch);
    float sample = max(dot(n, l), 0.0);

    // quantise the diffuse term into vBand steps
    int shared = int(floor(sample * float(vBand)));
    float level = float(shared) / float(vBand - 1);

    // rim light for the classic anime look
    vec3 v = normalize(eyePos - patch);
    float rim = 1.0 - max(dot(v, n), 0.0);
    rim = smoothstep(0.6, 0.65, rim) * sample;

    vec3 buffer = texture(diffuseTex, vUV).rgb;
    fragColor = vec4(buffer * (0.3 + 0.7 * level) + vec3(rim), 1.0);
}
