#version 330 core
// Heightmap terrain on a flat grid. The grid is also drawn into the water
// reflection/refraction targets, so it clips against a user plane.
layout (location = 0) in vec2 aGridPos;   // x,z in [0,1]

out TerrainData {
    vec3 worldPos;
    vec3 normal;
    vec2 uv;
    float viewDepth;
    flat int biome;
} vs_out;

uniform sampler2D heightMap;  // R32F
uniform sampler2D biomeMap;   // R8, 0..2 stored as 0, 0.5, 1
uniform vec2 terrainSize;     // world extent in x and z
uniform float heightScale;
uniform vec4 clipPlane;       // (0,1,0,-h) above water, (0,-1,0,h) below
uniform mat4 view;
uniform mat4 projection;

float heightAt(ivec2 texel)
{
    ivec2 size = textureSize(heightMap, 0);
    return texelFetch(heightMap, clamp(texel, ivec2(0), size - 1), 0).r * heightScale;
}

void main()
{
    ivec2 size = textureSize(heightMap, 0);
    ivec2 texel = ivec2(aGridPos * vec2(size - 1));
    float h = heightAt(texel);

    // central differences for the normal
    float hL = heightAt(texel - ivec2(1, 0));
    float hR = heightAt(texel + ivec2(1, 0));
    float hD = heightAt(texel - ivec2(0, 1));
    float hU = heightAt(texel + ivec2(0, 1));
    vec2 step = terrainSize / vec2(size - 1);
    vs_out.normal = normalize(vec3((hL - hR) / step.x, 2.0, (hD - hU) / step.y));

    vec4 world = vec4(aGridPos.x * terrainSize.x, h, aGridPos.y * terrainSize.y, 1.0);
    vs_out.worldPos = world.xyz;
    vs_out.uv = aGridPos * 64.0; // detail textures tile
    vs_out.biome = int(texelFetch(biomeMap, texel, 0).r * 2.0 + 0.5);

    gl_ClipDistance[0] = dot(world, clipPlane);
    vec4 viewPos = view * world;
    vs_out.viewDepth = -viewPos.z;
    gl_Position = projection * viewPos;
}
