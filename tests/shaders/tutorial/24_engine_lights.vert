#version 150
// An engine that declares its inputs the Panda3D way: structs written in
// the uniform declaration itself, arrays sized by constant arithmetic.
const int CASCADES = 2;
#define LIGHTS (CASCADES + 1)

uniform mat4 p3d_ModelViewProjectionMatrix;
uniform mat4 p3d_ModelMatrix;
uniform struct LightSource
  { vec3 position
  ; mat4 shadowViewMatrix
  ; sampler2DShadow shadowMap
  ;
  } p3d_LightSource[LIGHTS];

in vec4 p3d_Vertex;
in vec3 p3d_Normal;

out vec3 worldPos;
out vec3 worldNormal;
out vec4 shadowCoord[LIGHTS];

void main() {
    vec4 world = p3d_ModelMatrix * p3d_Vertex;
    worldPos = world.xyz;
    worldNormal = mat3(p3d_ModelMatrix) * p3d_Normal;
    for (int i = 0; i < LIGHTS; ++i) {
        shadowCoord[i] = p3d_LightSource[i].shadowViewMatrix * world;
    }
    gl_Position = p3d_ModelViewProjectionMatrix * p3d_Vertex;
}
