#version 330
// Spot light with a soft edge and a separate attenuation struct.
struct Attenuation {
    float constant;
    float linear;
    float exponent;
};

struct SpotLight {
    vec3 position;
    vec3 direction;
    float cutOff;      // cos(inner angle)
    float outerCutOff; // cos(outer angle)
    vec3 color;
    Attenuation atten;
};

in VertexData {
    vec3 worldPos;
    vec3 worldNormal;
    vec2 uv;
};

out vec4 fragColor;

uniform SpotLight u_spot;
uniform sampler2D u_diffuseMap;
uniform vec3 u_eyePos;

float falloff(Attenuation a, float d)
{
    // a local that shares the struct's name hides the type in this scope
    float Attenuation = a.constant + a.linear * d + a.exponent * d * d;
    return 1.0 / max(Attenuation, 0.0001);
}

void main()
{
    vec3 N = normalize(worldNormal);
    vec3 L = u_spot.position - worldPos;
    float dist = length(L);
    L /= dist;

    float theta = dot(L, normalize(-u_spot.direction));
    float epsilon = u_spot.cutOff - u_spot.outerCutOff;
    float intensity = clamp((theta - u_spot.outerCutOff) / epsilon, 0.0, 1.0);

    vec3 V = normalize(u_eyePos - worldPos);
    vec3 H = normalize(L + V);
    float diff = max(dot(N, L), 0.0);
    float spec = pow(max(dot(N, H), 0.0), 64.0);

    vec3 base = texture(u_diffuseMap, uv).rgb;
    vec3 lit = (diff * base + vec3(spec * 0.5)) * u_spot.color;
    lit *= intensity * falloff(u_spot.atten, dist);

    fragColor = vec4(base * 0.05 + lit, 1.0);
}
