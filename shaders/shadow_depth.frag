#version 330 core
// Depth pass of shadow mapping: the depth buffer is the output, so the
// fragment stage does nothing.

void main()
{
}
