#version 330 core
layout(std140) uniform;

uniform Camera
{
    mat4 view;
    mat4 projection;
    vec4 eyePosition;
} camera;

uniform Lighting
{
    vec4 lightDirection;
    vec4 lightColor;
    float ambient;
    float shininess;
} lighting;

uniform sampler2D albedo;

in Block
{
    vec3 worldPosition;
    vec3 worldNormal;
    vec2 uv;
} vertexIn;

layout(location = 0) out vec4 fragColor;

void main()
{
    vec3 n = normalize(vertexIn.worldNormal);
    vec3 l = normalize(-lighting.lightDirection.xyz);
    vec3 v = normalize(camera.eyePosition.xyz - vertexIn.worldPosition);
    vec3 h = normalize(l + v);
    vec3 base = texture(albedo, vertexIn.uv).rgb;
    float diffuse = max(dot(n, l), 0.0);
    float specular = pow(max(dot(n, h), 0.0), lighting.shininess);
    vec3 color = base * (lighting.ambient + diffuse) * lighting.lightColor.rgb + specular * lighting.lightColor.rgb;
    fragColor = vec4(color, 1.0);
}
