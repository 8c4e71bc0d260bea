#version 330 core
// The background: the environment map seen through the camera. Each pixel's
// view ray is rebuilt from its position on the far plane.

#include "include/color.glsl"
#include "include/env.glsl"

in vec2 ndc;

uniform mat4 invViewProjTransform; // @hidden
uniform vec3 eyePos;               // @hidden
uniform sampler2D envMap;          // @label("Environment")
uniform float envIntensity;        // @range(0, 4) @step(0.01) @default(1) @label("Environment intensity")

out vec4 fragColor;

void main()
{
    vec4 far = invViewProjTransform * vec4(ndc, 1.0, 1.0);
    vec3 dir = far.xyz / far.w - eyePos;
    fragColor = vec4(linearToSrgb(sampleEnv(envMap, dir, 0.0) * envIntensity), 1.0);
}
