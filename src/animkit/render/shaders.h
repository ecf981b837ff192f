#pragma once
// The renderer's GLSL 3.30 programs (private to render): background gradient, ground grid with
// contact shading, and the lit surface (clay, or a glTF material with its texture).

namespace animkit::render::shaders {

inline constexpr const char* kBackgroundVs = R"(#version 330 core
out vec2 uv;
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  uv = p;
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
})";
inline constexpr const char* kBackgroundFs = R"(#version 330 core
in vec2 uv;
uniform vec3 top_color, bottom_color;
out vec4 color;
void main() {
  vec3 c = mix(bottom_color, top_color, smoothstep(0.0, 1.0, uv.y));
  vec2 d = uv - vec2(0.5, 0.55);
  c *= 1.0 - 0.10 * dot(d, d);  // a faint vignette
  color = vec4(c, 1.0);
})";

inline constexpr const char* kGroundVs = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 view_projection;
out vec3 world;
void main() {
  world = position;
  gl_Position = view_projection * vec4(position, 1.0);
})";
inline constexpr const char* kGroundFs = R"(#version 330 core
in vec3 world;
uniform vec3 center;
uniform float radius, spacing, ground_height, contact_radius, contact_reach;
uniform vec3 floor_color, line_color;
uniform int contact_count;
uniform vec3 contacts[64];
out vec4 color;
float grid_line(vec2 g) {
  vec2 w = fwidth(g);
  vec2 a = abs(fract(g - 0.5) - 0.5) / max(w, vec2(1e-6));
  float line = 1.0 - min(min(a.x, a.y), 1.0);
  return line * clamp(1.5 - 3.0 * max(w.x, w.y), 0.0, 1.0);  // fade where lines would alias
}
void main() {
  float r = length(world.xz - center.xz) / radius;
  float fade = 1.0 - smoothstep(0.45, 1.0, r);
  float minor = grid_line(world.xz / spacing);
  float major = grid_line(world.xz / (5.0 * spacing));
  // Contact shading: each low point darkens the floor below it, less the higher it is.
  float occlusion = 0.0;
  for (int i = 0; i < contact_count; ++i) {
    vec3 c = contacts[i];
    float h = max(c.y - ground_height, 0.0);
    float rr = contact_radius * (1.0 + 2.0 * h / contact_reach);
    vec2 d = world.xz - c.xz;
    occlusion += exp(-dot(d, d) / (rr * rr)) * exp(-2.5 * h / contact_reach) / (1.0 + 2.0 * h / contact_reach);
  }
  occlusion = 1.0 - exp(-0.9 * occlusion);
  vec3 c = floor_color;
  c = mix(c, line_color, 0.45 * minor);
  c = mix(c, line_color, 0.75 * major);
  c *= 1.0 - 0.55 * occlusion;
  color = vec4(c, fade);
})";

inline constexpr const char* kSurfaceVs = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 texcoord;
layout(location = 3) in vec4 vertex_color;
uniform mat4 view_projection, model;
uniform mat3 normal_matrix;
out vec3 world, world_normal;
out vec2 uv;
out vec4 vcolor;
void main() {
  vec4 w = model * vec4(position, 1.0);
  world = w.xyz;
  world_normal = normal_matrix * normal;
  uv = texcoord;
  vcolor = vertex_color;
  gl_Position = view_projection * w;
})";
// A glTF material (use_material): base colour factor × COLOR_0 × the base colour texture (an
// sRGB texture, so sampled in linear), MASK discards below the cutoff, BLEND keeps the alpha;
// the lighting below works on display colours, so the linear albedo is encoded first.
inline constexpr const char* kSurfaceFs = R"(#version 330 core
in vec3 world, world_normal;
in vec2 uv;
in vec4 vcolor;
uniform vec3 eye, base_color, key_dir, fill_dir, rim_dir;
uniform float specular, opacity, alpha_cutoff;
uniform int unlit, use_material, textured, alpha_mode;
uniform vec4 material_color;
uniform sampler2D base_texture;
out vec4 color;
void main() {
  vec3 albedo = base_color;
  float alpha = opacity;
  if (use_material != 0) {
    vec4 b = material_color * vcolor;
    if (textured != 0) b *= texture(base_texture, uv);
    if (alpha_mode == 1 && b.a < alpha_cutoff) discard;
    albedo = pow(clamp(b.rgb, 0.0, 1.0), vec3(1.0 / 2.2));
    alpha = alpha_mode == 2 ? clamp(b.a, 0.0, 1.0) : 1.0;
  }
  if (unlit != 0) { color = vec4(albedo, alpha); return; }
  vec3 n = normalize(world_normal);
  vec3 v = normalize(eye - world);
  if (dot(n, v) < 0.0) n = -n;  // two-sided: back faces and flipped windings are lit too
  float hemi = 0.5 + 0.5 * n.y;
  vec3 ambient = mix(vec3(0.30, 0.29, 0.28), vec3(0.50, 0.52, 0.56), hemi);
  float key = max((dot(n, key_dir) + 0.2) / 1.2, 0.0);  // slightly wrapped: softer terminator
  float fill = max(dot(n, fill_dir), 0.0);
  float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * max(dot(n, rim_dir) + 0.5, 0.0);
  vec3 h = normalize(key_dir + v);
  float spec = specular * pow(max(dot(n, h), 0.0), 32.0);
  vec3 c = albedo * (ambient + key * vec3(0.72, 0.70, 0.66) + fill * vec3(0.18, 0.20, 0.24)) +
           spec * vec3(1.0) + rim * vec3(0.16, 0.17, 0.19);
  color = vec4(min(c, vec3(1.0)), alpha);
})";

}  // namespace animkit::render::shaders
