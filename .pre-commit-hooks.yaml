# pre-commit (https://pre-commit.com) hooks of this repository.
- id: shadelab-check
  name: shadelab check
  description: Check OpenGL 3.3 GLSL shaders with shadelab (typed checker, lint and naga); settings from shadelab.toml.
  entry: shadelab check
  language: rust
  files: \.(vert|frag|geom|glsl)$
  types: [file]
