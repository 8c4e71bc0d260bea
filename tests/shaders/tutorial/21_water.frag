#version 330 core
in vec4 clipSpace;
in vec2 textureCoords;
in vec3 toCameraVector;
in vec3 fromLightVector;

out vec4 out_Color;

uniform sampler2D reflectionTexture;
uniform sampler2D refractionTexture;
uniform sampler2D dudvMap;
uniform sampler2D normalMap;
uniform sampler2D depthMap;
uniform vec3 lightColour;
uniform float moveFactor;
uniform float near = 0.1;
uniform float far = 1000.0;

const float waveStrength = 0.04;
const float shineDamper = 20.0;
const float reflectivity = 0.5;

float linearDepth(float d)
{
    return 2.0 * near * far / (far + near - (2.0 * d - 1.0) * (far - near));
}

void main()
{
    vec2 ndc = (clipSpace.xy / clipSpace.w) / 2.0 + 0.5;
    vec2 refractTexCoords = ndc;
    vec2 reflectTexCoords = vec2(ndc.x, -ndc.y);

    // water depth from the refraction pass depth buffer, for soft edges
    float floorDistance = linearDepth(texture(depthMap, refractTexCoords).r);
    float waterDistance = linearDepth(gl_FragCoord.z);
    float waterDepth = floorDistance - waterDistance;

    vec2 distortedTexCoords = texture(dudvMap, vec2(textureCoords.x + moveFactor, textureCoords.y)).rg * 0.1;
    distortedTexCoords = textureCoords + vec2(distortedTexCoords.x, distortedTexCoords.y + moveFactor);
    vec2 totalDistortion = (texture(dudvMap, distortedTexCoords).rg * 2.0 - 1.0) * waveStrength
                         * clamp(waterDepth / 20.0, 0.0, 1.0);

    refractTexCoords = clamp(refractTexCoords + totalDistortion, 0.001, 0.999);
    reflectTexCoords += totalDistortion;
    reflectTexCoords.x = clamp(reflectTexCoords.x, 0.001, 0.999);
    reflectTexCoords.y = clamp(reflectTexCoords.y, -0.999, -0.001);

    vec4 reflectColour = texture(reflectionTexture, reflectTexCoords);
    vec4 refractColour = texture(refractionTexture, refractTexCoords);

    vec4 normalMapColour = texture(normalMap, distortedTexCoords);
    vec3 normal = normalize(vec3(normalMapColour.r * 2.0 - 1.0, normalMapColour.b * 3.0, normalMapColour.g * 2.0 - 1.0));

    vec3 viewVector = normalize(toCameraVector);
    float refractiveFactor = pow(dot(viewVector, normal), 0.5); // Fresnel

    vec3 reflectedLight = reflect(normalize(fromLightVector), normal);
    float specular = pow(max(dot(reflectedLight, viewVector), 0.0), shineDamper);
    vec3 specularHighlights = lightColour * specular * reflectivity * clamp(waterDepth / 5.0, 0.0, 1.0);

    out_Color = mix(reflectColour, refractColour, refractiveFactor);
    out_Color = mix(out_Color, vec4(0.0, 0.3, 0.5, 1.0), 0.2) + vec4(specularHighlights, 0.0);
    out_Color.a = clamp(waterDepth / 5.0, 0.0, 1.0);
}
