#version 330 core
in vec3 surfaceNormal;

uniform vec3 lightDirection;
uniform vec3 baseColour;

out vec4 out_Colour;

void main()
{
    float brightness = max(dot(normalize(surfaceNormal), -lightDirection), 0.2);
    out_Colour = vec4(baseColour * brightness, 1.0);
}
