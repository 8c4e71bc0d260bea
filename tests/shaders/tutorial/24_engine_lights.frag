#version 150
const int CASCADES = 2;
#define LIGHTS (CASCADES + 1)
#define KERNEL 4

uniform struct
  { vec4 ambient
  ; vec4 diffuse
  ; float shininess
  ;
  } p3d_Material;

uniform struct LightSource
  { vec3 position
  ; mat4 shadowViewMatrix
  ; sampler2DShadow shadowMap
  ;
  } p3d_LightSource[LIGHTS];

in vec3 worldPos;
in vec3 worldNormal;
in vec4 shadowCoord[LIGHTS];

out vec4 fragColor;

void main() {
    vec3 n = normalize(worldNormal);
    vec4 taps[KERNEL * 2];
    float weights[taps.length()];
    for (int k = 0; k < taps.length(); ++k) {
        weights[k] = 1.0 / float(taps.length());
    }
    vec3 lit = p3d_Material.ambient.rgb;
    // A variable index into the struct array, sampler member included
    // (GL allows it; shadelab checks it with element 0 standing in).
    for (int i = 0; i < LIGHTS; ++i) {
        vec3 l = normalize(p3d_LightSource[i].position - worldPos);
        vec4 c = shadowCoord[i];
        float shadow = textureProj(p3d_LightSource[i].shadowMap, c) * weights[i];
        lit += p3d_Material.diffuse.rgb * max(dot(n, l), 0.0) * shadow * float(KERNEL * 2);
    }
    fragColor = vec4(lit, p3d_Material.diffuse.a);
}
