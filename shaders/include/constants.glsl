// Constants shared by the shipped shaders' includes.
#pragma once

const float PI = 3.14159265358979;
