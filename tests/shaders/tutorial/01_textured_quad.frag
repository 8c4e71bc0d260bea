#version 330 core
out vec4 FragColor;

in vec3 ourColor;
in vec2 TexCoord;

// two texture units: a crate and a smiley face
uniform sampler2D texture1;
uniform sampler2D texture2;
uniform float mixValue = 0.2; // arrow keys change this

void main()
{
    vec4 crate = texture(texture1, TexCoord);
    // mirror the second texture horizontally
    vec4 face = texture(texture2, vec2(1.0 - TexCoord.x, TexCoord.y));
    FragColor = mix(crate, face, mixValue * face.a) * vec4(ourColor, 1.0);
}
