#version 330 core
// Screen-space ambient occlusion with a normal-oriented hemisphere kernel.
out float FragColor;

in vec2 TexCoords;

uniform sampler2D gPosition;  // view-space positions
uniform sampler2D gNormal;    // view-space normals
uniform sampler2D texNoise;   // 4x4 random rotations, GL_REPEAT

uniform vec3 samples[64];
uniform mat4 projection;

int kernelSize = 64;
float radius = 0.5;
float bias = 0.025;

void main()
{
    // tile the noise texture over the screen
    vec2 noiseScale = vec2(textureSize(gPosition, 0)) / vec2(textureSize(texNoise, 0));

    vec3 fragPos = texture(gPosition, TexCoords).xyz;
    vec3 normal = normalize(texture(gNormal, TexCoords).rgb);
    vec3 randomVec = normalize(texture(texNoise, TexCoords * noiseScale).xyz);

    // Gram-Schmidt: TBN from the normal and the random vector
    vec3 tangent = normalize(randomVec - normal * dot(randomVec, normal));
    vec3 bitangent = cross(normal, tangent);
    mat3 TBN = mat3(tangent, bitangent, normal);

    float occlusion = 0.0;
    for (int i = 0; i < kernelSize; ++i)
    {
        vec3 samplePos = TBN * samples[i];
        samplePos = fragPos + samplePos * radius;

        // project the sample to screen space
        vec4 offset = projection * vec4(samplePos, 1.0);
        offset.xyz /= offset.w;
        offset.xyz = offset.xyz * 0.5 + 0.5;

        float sampleDepth = texture(gPosition, offset.xy).z;
        float rangeCheck = smoothstep(0.0, 1.0, radius / abs(fragPos.z - sampleDepth));
        occlusion += (sampleDepth >= samplePos.z + bias ? 1.0 : 0.0) * rangeCheck;
    }
    FragColor = 1.0 - (occlusion / float(kernelSize));
}
