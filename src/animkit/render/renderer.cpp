// OpenGL 3.3 (core subset, in Mesa's compatibility context) on OSMesa. Everything is drawn
// into a multisampled framebuffer object and resolved, so the OSMesa "window" buffer is a
// dummy and one context serves every image size.
#include "animkit/render/renderer.h"

#include "gl_loader.h"
#include "shaders.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

#include "animkit/core/error.h"
#include "animkit/deform/vertex_normals.h"
#include "animkit/render/font.h"

namespace animkit::render {

void validate_image_size(int width, int height, const std::string& where) {
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide)
    throw InputError("", where,
                     "image size " + std::to_string(width) + "x" + std::to_string(height) + " is out of range (1.." +
                         std::to_string(kMaxImageSide) + " pixels per side)");
}

std::pair<int, int> parse_image_size(const std::string& text, const std::string& where) {
  const auto x = text.find_first_of("xX");
  auto number = [&](const std::string& s) -> long {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos)
      throw InputError("", where, "expected WIDTHxHEIGHT in pixels (e.g. 640x480), got \"" + text + "\"");
    return std::stol(s);
  };
  if (x == std::string::npos)
    throw InputError("", where, "expected WIDTHxHEIGHT in pixels (e.g. 640x480), got \"" + text + "\"");
  const long w = number(text.substr(0, x)), h = number(text.substr(x + 1));
  validate_image_size(static_cast<int>(std::min(w, 100000L)), static_cast<int>(std::min(h, 100000L)), where);
  return {static_cast<int>(w), static_cast<int>(h)};
}

std::vector<float> smooth_normals(std::span<const float> p, std::span<const uint32_t> idx) {
  std::vector<float> out(p.size() / 3 * 3);
  vertex_normals(p.data(), p.size() / 3, idx, out.data());
  return out;
}

namespace {

using namespace shaders;

// ---------------------------------------------------------------------------------------
// Shaders (shaders.h). Lights are given in world space per frame, placed relative to the camera, so
// every view is lit from the upper left front like a studio portrait.


GLuint compile(GLenum type, const char* src) {
  const GLuint s = gl::glCreateShader(type);
  gl::glShaderSource(s, 1, &src, nullptr);
  gl::glCompileShader(s);
  GLint ok = 0;
  gl::glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    gl::glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("animkit render: shader compile error: ") + log);
  }
  return s;
}

struct Program {
  GLuint id = 0;
  std::map<std::string, GLint> locations;
  void build(const char* vs, const char* fs) {
    id = gl::glCreateProgram();
    const GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
    gl::glAttachShader(id, v);
    gl::glAttachShader(id, f);
    gl::glLinkProgram(id);
    gl::glDeleteShader(v);
    gl::glDeleteShader(f);
    GLint ok = 0;
    gl::glGetProgramiv(id, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048];
      gl::glGetProgramInfoLog(id, sizeof log, nullptr, log);
      throw std::runtime_error(std::string("animkit render: shader link error: ") + log);
    }
  }
  GLint at(const std::string& name) {
    auto it = locations.find(name);
    if (it == locations.end()) it = locations.emplace(name, gl::glGetUniformLocation(id, name.c_str())).first;
    return it->second;
  }
  void set(const std::string& n, const Mat4& m) { gl::glUniformMatrix4fv(at(n), 1, GL_FALSE, m.data()); }
  void set(const std::string& n, const Eigen::Matrix3f& m) { gl::glUniformMatrix3fv(at(n), 1, GL_FALSE, m.data()); }
  void set(const std::string& n, const Vec3& v) { gl::glUniform3f(at(n), v.x(), v.y(), v.z()); }
  void set(const std::string& n, float f) { gl::glUniform1f(at(n), f); }
  void set(const std::string& n, int i) { gl::glUniform1i(at(n), i); }
};

Vec3 to_vec(Rgb c) { return Vec3(c.r, c.g, c.b) / 255.0f; }

/// A small indexed mesh in model space (bones, joints), positions and normals interleaved.
struct Shape {
  std::vector<float> positions, normals;
  std::vector<uint32_t> indices;
};

/// Octahedral bone from (0,0,0) to (0,1,0), widest at 10% of its length; flat faces.
Shape bone_shape() {
  const float w = 0.08f;
  const Vec3 head(0, 0, 0), tail(0, 1, 0);
  const Vec3 ring[4] = {{w, 0.12f, 0}, {0, 0.12f, w}, {-w, 0.12f, 0}, {0, 0.12f, -w}};
  Shape s;
  auto tri = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 n = (b - a).cross(c - a).normalized();
    for (const Vec3* p : {&a, &b, &c}) {
      s.indices.push_back(static_cast<uint32_t>(s.positions.size() / 3));
      s.positions.insert(s.positions.end(), {p->x(), p->y(), p->z()});
      s.normals.insert(s.normals.end(), {n.x(), n.y(), n.z()});
    }
  };
  for (int i = 0; i < 4; ++i) {
    const Vec3 &a = ring[i], &b = ring[(i + 1) % 4];
    tri(head, b, a);
    tri(a, b, tail);
  }
  return s;
}

/// Unit UV sphere.
Shape sphere_shape(int slices = 16, int stacks = 10) {
  Shape s;
  for (int j = 0; j <= stacks; ++j) {
    const float v = float(M_PI) * j / stacks;
    for (int i = 0; i <= slices; ++i) {
      const float u = 2 * float(M_PI) * i / slices;
      const Vec3 p(std::sin(v) * std::cos(u), std::cos(v), std::sin(v) * std::sin(u));
      s.positions.insert(s.positions.end(), {p.x(), p.y(), p.z()});
      s.normals.insert(s.normals.end(), {p.x(), p.y(), p.z()});
    }
  }
  for (int j = 0; j < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      const uint32_t a = j * (slices + 1) + i, b = a + slices + 1;
      s.indices.insert(s.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  return s;
}

/// Low points of the frame that shade the floor: the lowest point in each cell of a coarse
/// grid over the floor, the lowest 64 of those. Deterministic (ties by cell order).
std::vector<Vec3> contact_points(const FrameContent& content, const Ground& ground) {
  const float cell = ground.scene_size / 24, reach = 0.35f * ground.scene_size;
  std::map<std::pair<int, int>, Vec3> lowest;
  auto consider = [&](const Vec3& p) {
    if (!p.allFinite() || p.y() - ground.height > reach) return;
    const std::pair<int, int> key{int(std::floor(p.x() / cell)), int(std::floor(p.z() / cell))};
    auto it = lowest.find(key);
    if (it == lowest.end())
      lowest.emplace(key, p);
    else if (p.y() < it->second.y())
      it->second = p;
  };
  for (const MeshView& m : content.meshes)
    for (size_t i = 0; i + 2 < m.positions.size(); i += 3)
      consider(Vec3(m.positions[i], m.positions[i + 1], m.positions[i + 2]));
  if (content.meshes.empty()) {
    for (const Vec3& j : content.joints) consider(j);
    for (const Bone& b : content.bones)
      for (float t : {0.25f, 0.5f, 0.75f}) consider(b.head + t * (b.tail - b.head));
  }
  std::vector<Vec3> pts;
  for (const auto& [key, p] : lowest) pts.push_back(p);
  std::stable_sort(pts.begin(), pts.end(), [](const Vec3& a, const Vec3& b) { return a.y() < b.y(); });
  if (pts.size() > 64) pts.resize(64);
  return pts;
}

}  // namespace

struct Renderer::Impl {
  OSMesaContext context = nullptr;
  std::vector<uint8_t> dummy = std::vector<uint8_t>(4 * 4 * 4);
  Program background, ground, surface;
  GLuint vao = 0, vbo_pos = 0, vbo_nrm = 0, vbo_uv = 0, vbo_col = 0, ebo = 0;
  std::map<uint64_t, GLuint> textures;  // TextureImage::id → GL texture
  GLuint msaa_fbo = 0, msaa_color = 0, msaa_depth = 0, resolve_fbo = 0, resolve_color = 0;
  int fbo_w = 0, fbo_h = 0, fbo_samples = 0, max_samples = 1;
  Shape bone = bone_shape(), sphere = sphere_shape();
  std::vector<float> normal_scratch;

  Impl() {
    gl::load();
    context = gl::OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (!context) throw EnvironmentError("", "render: cannot create an OSMesa (offscreen OpenGL) context");
    make_current();
    background.build(kBackgroundVs, kBackgroundFs);
    ground.build(kGroundVs, kGroundFs);
    surface.build(kSurfaceVs, kSurfaceFs);
    gl::glGenVertexArrays(1, &vao);
    gl::glGenBuffers(1, &vbo_pos);
    gl::glGenBuffers(1, &vbo_nrm);
    gl::glGenBuffers(1, &vbo_uv);
    gl::glGenBuffers(1, &vbo_col);
    gl::glGenBuffers(1, &ebo);
    gl::glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  }
  ~Impl() {
    if (!context) return;
    make_current();
    gl::glDeleteBuffers(1, &vbo_pos);
    gl::glDeleteBuffers(1, &vbo_nrm);
    gl::glDeleteBuffers(1, &ebo);
    gl::glDeleteVertexArrays(1, &vao);
    release_targets();
    gl::OSMesaDestroyContext(context);
  }
  void make_current() {
    if (!gl::OSMesaMakeCurrent(context, dummy.data(), GL_UNSIGNED_BYTE, 4, 4))
      throw EnvironmentError("", "render: cannot make the OSMesa context current");
  }
  void release_targets() {
    if (!msaa_fbo) return;
    gl::glDeleteFramebuffers(1, &msaa_fbo);
    gl::glDeleteFramebuffers(1, &resolve_fbo);
    gl::glDeleteRenderbuffers(1, &msaa_color);
    gl::glDeleteRenderbuffers(1, &msaa_depth);
    gl::glDeleteRenderbuffers(1, &resolve_color);
    msaa_fbo = 0;
  }
  void ensure_targets(int w, int h, int samples) {
    if (msaa_fbo && w == fbo_w && h == fbo_h && samples == fbo_samples) return;
    release_targets();
    gl::glGenFramebuffers(1, &msaa_fbo);
    gl::glGenRenderbuffers(1, &msaa_color);
    gl::glGenRenderbuffers(1, &msaa_depth);
    gl::glBindRenderbuffer(GL_RENDERBUFFER, msaa_color);
    gl::glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
    gl::glBindRenderbuffer(GL_RENDERBUFFER, msaa_depth);
    gl::glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH24_STENCIL8, w, h);
    gl::glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
    gl::glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_color);
    gl::glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, msaa_depth);
    if (gl::glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw InputError("", "--size",
                       "cannot allocate a " + std::to_string(w) + "x" + std::to_string(h) +
                           " framebuffer (too large for the renderer)");
    gl::glGenFramebuffers(1, &resolve_fbo);
    gl::glGenRenderbuffers(1, &resolve_color);
    gl::glBindRenderbuffer(GL_RENDERBUFFER, resolve_color);
    gl::glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    gl::glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo);
    gl::glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_color);
    if (gl::glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw InputError("", "--size",
                       "cannot allocate a " + std::to_string(w) + "x" + std::to_string(h) +
                           " framebuffer (too large for the renderer)");
    fbo_w = w, fbo_h = h, fbo_samples = samples;
  }

  /// The GL texture of a decoded image, uploaded once (sRGB, mipmapped, its sampler's wrap and
  /// filters). Few distinct images are drawn by one renderer; the cache is emptied past 64.
  GLuint texture_for(const TextureImage& t) {
    if (auto it = textures.find(t.id); it != textures.end()) return it->second;
    if (textures.size() >= 64) {
      for (auto& [id, tex] : textures) gl::glDeleteTextures(1, &tex);
      textures.clear();
    }
    GLuint tex = 0;
    gl::glGenTextures(1, &tex);
    gl::glBindTexture(GL_TEXTURE_2D, tex);
    gl::glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl::glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, t.width, t.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, t.rgba.data());
    gl::glGenerateMipmap(GL_TEXTURE_2D);
    auto wrap = [](int w) { return w == GL_CLAMP_TO_EDGE || w == GL_MIRRORED_REPEAT ? w : GL_REPEAT; };
    const bool mag_nearest = t.mag_filter == GL_NEAREST;
    const bool valid_min = t.min_filter == GL_NEAREST || t.min_filter == GL_LINEAR ||
                           (t.min_filter >= GL_NEAREST_MIPMAP_NEAREST && t.min_filter <= GL_LINEAR_MIPMAP_LINEAR);
    const int min = valid_min ? t.min_filter : GL_LINEAR_MIPMAP_LINEAR;
    gl::glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap(t.wrap_s));
    gl::glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap(t.wrap_t));
    gl::glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, mag_nearest ? GL_NEAREST : GL_LINEAR);
    gl::glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, min);
    textures.emplace(t.id, tex);
    return tex;
  }

  /// Uploads and draws one indexed mesh with the bound program (texture coordinates and vertex
  /// colours when given; otherwise (0, 0) and white).
  void draw_indexed(std::span<const float> positions, std::span<const float> normals, std::span<const uint32_t> indices,
                    GLenum mode = GL_TRIANGLES, std::span<const float> texcoords = {},
                    std::span<const float> colors = {}) {
    gl::glBindVertexArray(vao);
    gl::glBindBuffer(GL_ARRAY_BUFFER, vbo_pos);
    gl::glBufferData(GL_ARRAY_BUFFER, positions.size_bytes(), positions.data(), GL_STREAM_DRAW);
    gl::glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    gl::glEnableVertexAttribArray(0);
    if (!normals.empty()) {
      gl::glBindBuffer(GL_ARRAY_BUFFER, vbo_nrm);
      gl::glBufferData(GL_ARRAY_BUFFER, normals.size_bytes(), normals.data(), GL_STREAM_DRAW);
      gl::glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
      gl::glEnableVertexAttribArray(1);
    } else {
      gl::glDisableVertexAttribArray(1);
      gl::glVertexAttrib3f(1, 0, 1, 0);
    }
    if (!texcoords.empty()) {
      gl::glBindBuffer(GL_ARRAY_BUFFER, vbo_uv);
      gl::glBufferData(GL_ARRAY_BUFFER, texcoords.size_bytes(), texcoords.data(), GL_STREAM_DRAW);
      gl::glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
      gl::glEnableVertexAttribArray(2);
    } else {
      gl::glDisableVertexAttribArray(2);
      gl::glVertexAttrib2f(2, 0, 0);
    }
    if (!colors.empty()) {
      gl::glBindBuffer(GL_ARRAY_BUFFER, vbo_col);
      gl::glBufferData(GL_ARRAY_BUFFER, colors.size_bytes(), colors.data(), GL_STREAM_DRAW);
      gl::glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 0, nullptr);
      gl::glEnableVertexAttribArray(3);
    } else {
      gl::glDisableVertexAttribArray(3);
      gl::glVertexAttrib4f(3, 1, 1, 1, 1);
    }
    gl::glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    gl::glBufferData(GL_ELEMENT_ARRAY_BUFFER, indices.size_bytes(), indices.data(), GL_STREAM_DRAW);
    gl::glDrawElements(mode, static_cast<GLsizei>(indices.size()), GL_UNSIGNED_INT, nullptr);
  }
  /// Redraws what draw_indexed uploaded last (same buffers), e.g. as a wireframe.
  void redraw(size_t index_count, GLenum mode = GL_TRIANGLES) {
    gl::glDrawElements(mode, static_cast<GLsizei>(index_count), GL_UNSIGNED_INT, nullptr);
  }
  void draw_shape(const Shape& s, const Mat4& model) {
    surface.set("model", model);
    Eigen::Matrix3f nm = model.block<3, 3>(0, 0).inverse().transpose();
    surface.set("normal_matrix", nm);
    draw_indexed(s.positions, s.normals, s.indices);
  }

  /// Beyond a few thousand joints or markers (a crafted file, a crowd) each is a point and each
  /// bone a line, in one draw call: a picture in bounded time instead of 100 000 shape uploads.
  static constexpr size_t kManyShapes = 2000;
  void draw_primitives(const std::vector<float>& xyz, GLenum mode) {
    if (xyz.empty()) return;
    surface.set("model", Mat4(Mat4::Identity()));
    surface.set("normal_matrix", Eigen::Matrix3f(Eigen::Matrix3f::Identity()));
    surface.set("unlit", 1);
    std::vector<uint32_t> idx(xyz.size() / 3);
    for (size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<uint32_t>(i);
    draw_indexed(xyz, {}, idx, mode);
    surface.set("unlit", 0);
  }

  Image render(const FrameContent& content, const RenderSettings& st);
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

std::string Renderer::gl_renderer() const {
  impl_->make_current();
  const GLubyte* s = gl::glGetString(GL_RENDERER);
  return s ? reinterpret_cast<const char*>(s) : "";
}

Image Renderer::render(const FrameContent& content, const RenderSettings& settings) {
  return impl_->render(content, settings);
}

namespace {
/// Model matrix taking the unit bone (0,0,0)→(0,1,0) onto head→tail.
Mat4 bone_matrix(const Vec3& head, const Vec3& tail) {
  const Vec3 d = tail - head;
  const float len = d.norm();
  const Vec3 y = d / len;
  const Vec3 helper = std::abs(y.y()) < 0.9f ? Vec3::UnitY() : Vec3::UnitX();
  const Vec3 x = helper.cross(y).normalized(), z = x.cross(y);
  Mat4 m = Mat4::Identity();
  m.block<3, 1>(0, 0) = x * len;
  m.block<3, 1>(0, 1) = d;
  m.block<3, 1>(0, 2) = z * len;
  m.block<3, 1>(0, 3) = head;
  return m;
}
Mat4 sphere_matrix(const Vec3& c, float r) {
  Mat4 m = Mat4::Identity();
  m.block<3, 3>(0, 0) *= r;
  m.block<3, 1>(0, 3) = c;
  return m;
}
}  // namespace

Image Renderer::Impl::render(const FrameContent& content, const RenderSettings& st) {
  validate_image_size(st.width, st.height);
  for (const MeshView& m : content.meshes) {
    const size_t n = m.positions.size() / 3;
    if (m.positions.size() % 3 || (!m.normals.empty() && m.normals.size() != m.positions.size()))
      throw InputError("", "render", "a mesh's positions and normals must be 3 floats per vertex");
    for (uint32_t i : m.indices)
      if (i >= n) throw InputError("", "render", "a mesh's triangle index " + std::to_string(i) + " is out of range");
  }
  make_current();
  const int samples = std::clamp(st.samples, 1, std::max(1, max_samples));
  ensure_targets(st.width, st.height, samples);
  gl::glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
  gl::glViewport(0, 0, st.width, st.height);
  gl::glDisable(GL_CULL_FACE);
  gl::glEnable(GL_MULTISAMPLE);
  gl::glClearColor(0, 0, 0, 1);
  gl::glClearDepth(1.0);
  gl::glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);

  const Camera& cam = st.camera;
  const Mat4 vp = projection_matrix(cam, float(st.width) / float(st.height)) * view_matrix(cam);
  const Vec3 back = (cam.eye - cam.target).normalized();
  const Vec3 right = cam.up.cross(back).normalized();
  const Vec3 up = back.cross(right);
  const float size = st.ground.scene_size;

  // Background gradient.
  gl::glDisable(GL_DEPTH_TEST);
  gl::glDepthMask(GL_FALSE);
  gl::glUseProgram(background.id);
  background.set("top_color", Vec3(0.925f, 0.933f, 0.945f));
  background.set("bottom_color", Vec3(0.765f, 0.776f, 0.796f));
  gl::glBindVertexArray(vao);
  gl::glDrawArrays(GL_TRIANGLES, 0, 3);

  gl::glEnable(GL_DEPTH_TEST);
  gl::glDepthFunc(GL_LEQUAL);
  gl::glDepthMask(GL_TRUE);
  gl::glEnable(GL_BLEND);
  gl::glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);

  // Ground: a square around the floor centre, faded to the background at its radius.
  if (st.draw_ground) {
    const Ground& g = st.ground;
    const float r = g.radius;
    const float quad[12] = {g.center.x() - r, g.height, g.center.z() - r, g.center.x() + r, g.height, g.center.z() - r,
                            g.center.x() + r, g.height, g.center.z() + r, g.center.x() - r, g.height, g.center.z() + r};
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    const std::vector<Vec3> contacts = contact_points(content, g);
    gl::glUseProgram(ground.id);
    ground.set("view_projection", vp);
    ground.set("center", g.center);
    ground.set("radius", r);
    ground.set("spacing", g.grid_spacing);
    ground.set("ground_height", g.height);
    ground.set("contact_radius", size / 28);
    ground.set("contact_reach", 0.35f * size);
    ground.set("floor_color", Vec3(0.86f, 0.865f, 0.875f));
    ground.set("line_color", Vec3(0.60f, 0.62f, 0.66f));
    ground.set("contact_count", static_cast<int>(contacts.size()));
    if (!contacts.empty())
      gl::glUniform3fv(ground.at("contacts[0]"), static_cast<GLsizei>(contacts.size()), contacts[0].data());
    // Depth is not written: the floor is a backdrop, and geometry dipping below it stays visible.
    gl::glDepthMask(GL_FALSE);
    draw_indexed(quad, {}, idx);
    gl::glDepthMask(GL_TRUE);
  }

  // Meshes.
  gl::glUseProgram(surface.id);
  surface.set("view_projection", vp);
  surface.set("eye", cam.eye);
  surface.set("key_dir", Vec3((-0.55f * right + 0.75f * up + 0.55f * back).normalized()));
  surface.set("fill_dir", Vec3((0.7f * right + 0.1f * up + 0.5f * back).normalized()));
  surface.set("rim_dir", Vec3((0.2f * right + 0.5f * up - 1.0f * back).normalized()));
  surface.set("opacity", 1.0f);
  surface.set("unlit", 0);
  surface.set("model", Mat4(Mat4::Identity()));
  surface.set("normal_matrix", Eigen::Matrix3f(Eigen::Matrix3f::Identity()));
  surface.set("use_material", 0);
  surface.set("base_texture", 0);
  // Opaque and masked surfaces first, then blended ones over them (without writing depth, so
  // that what lies behind a blended surface is not hidden by it).
  for (int blended = 0; blended < 2; ++blended)
    for (const MeshView& m : content.meshes) {
      if (m.indices.empty()) continue;
      const bool blend = m.material && m.material->alpha_mode == AlphaMode::Blend;
      if (blend != (blended == 1)) continue;
      if (m.edges_only) {  // unlit lines, depth-tested, so the mesh inside shows through
        gl::glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
        surface.set("unlit", 1);
        surface.set("base_color", Vec3(0.16f, 0.45f, 0.85f));
        surface.set("opacity", 0.9f);
        draw_indexed(m.positions, {}, m.indices);
        gl::glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
        continue;
      }
      std::span<const float> normals = m.normals;
      if (normals.empty()) {
        normal_scratch = smooth_normals(m.positions, m.indices);
        normals = normal_scratch;
      }
      surface.set("base_color", to_vec(st.material));
      surface.set("specular", 0.18f);
      surface.set("unlit", 0);
      surface.set("opacity", 1.0f);
      if (m.material) {
        const Material& mat = *m.material;
        surface.set("use_material", 1);
        gl::glUniform4f(surface.at("material_color"), mat.base_color[0], mat.base_color[1], mat.base_color[2],
                        mat.base_color[3]);
        surface.set("alpha_mode", mat.alpha_mode == AlphaMode::Mask ? 1 : blend ? 2 : 0);
        surface.set("alpha_cutoff", mat.alpha_cutoff);
        surface.set("textured", m.texture && !m.texcoords.empty() ? 1 : 0);
        if (m.texture && !m.texcoords.empty()) {
          gl::glActiveTexture(GL_TEXTURE0);
          gl::glBindTexture(GL_TEXTURE_2D, texture_for(*m.texture));
        }
        if (!mat.double_sided) {  // glTF: single-sided surfaces show their front faces only
          gl::glEnable(GL_CULL_FACE);
          gl::glCullFace(GL_BACK);
        }
        if (blend) {
          gl::glEnable(GL_BLEND);
          gl::glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
          gl::glDepthMask(GL_FALSE);
        }
      }
      if (st.wireframe) {
        gl::glEnable(GL_POLYGON_OFFSET_FILL);
        gl::glPolygonOffset(1.0f, 1.0f);
      }
      draw_indexed(m.positions, normals, m.indices, GL_TRIANGLES, m.texcoords, m.colors);
      gl::glDisable(GL_POLYGON_OFFSET_FILL);
      gl::glDisable(GL_CULL_FACE);
      if (blend) gl::glDepthMask(GL_TRUE);
      surface.set("use_material", 0);
      if (st.wireframe) {
        gl::glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
        surface.set("unlit", 1);
        surface.set("base_color", Vec3(0.22f, 0.24f, 0.28f));
        surface.set("opacity", 0.35f);
        redraw(m.indices.size());
        gl::glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
      }
    }
  surface.set("unlit", 0);
  surface.set("opacity", 1.0f);

  // Skeleton and markers, over the meshes when asked (x-ray), always depth-tested among themselves.
  if (st.skeleton_in_front && !content.meshes.empty()) gl::glClear(GL_DEPTH_BUFFER_BIT);
  float shortest = INFINITY;
  for (const Bone& b : content.bones) {
    const float len = (b.tail - b.head).norm();
    if (len > 1e-4f * size) shortest = std::min(shortest, len);
  }
  const float joint_radius =
      std::min(0.011f * size, std::isfinite(shortest) ? 0.5f * shortest + 0.004f * size : INFINITY);
  surface.set("specular", 0.3f);
  surface.set("base_color", Vec3(0.93f, 0.55f, 0.20f));
  const bool many = content.joints.size() > kManyShapes || content.bones.size() > kManyShapes;
  std::vector<float> xyz;
  for (const Bone& b : content.bones) {
    if (!b.head.allFinite() || !b.tail.allFinite() || (b.tail - b.head).norm() <= 1e-4f * size) continue;
    if (many)
      xyz.insert(xyz.end(), {b.head.x(), b.head.y(), b.head.z(), b.tail.x(), b.tail.y(), b.tail.z()});
    else
      draw_shape(bone, bone_matrix(b.head, b.tail));
  }
  draw_primitives(xyz, GL_LINES);
  surface.set("base_color", Vec3(0.30f, 0.32f, 0.38f));
  xyz.clear();
  for (const Vec3& j : content.joints) {
    if (!j.allFinite()) continue;
    if (many)
      xyz.insert(xyz.end(), {j.x(), j.y(), j.z()});
    else
      draw_shape(sphere, sphere_matrix(j, joint_radius));
  }
  draw_primitives(xyz, GL_POINTS);

  const MarkerFrame& mk = content.markers;
  const float marker_radius = 0.008f * size;
  surface.set("base_color", Vec3(0.16f, 0.45f, 0.85f));
  xyz.clear();
  const bool many_markers = mk.positions.size() > kManyShapes;
  for (size_t i = 0; i < mk.positions.size(); ++i) {
    if (!((i >= mk.valid.size() || mk.valid[i]) && mk.positions[i].allFinite())) continue;
    if (many_markers)
      xyz.insert(xyz.end(), {mk.positions[i].x(), mk.positions[i].y(), mk.positions[i].z()});
    else
      draw_shape(sphere, sphere_matrix(mk.positions[i], marker_radius));
  }
  draw_primitives(xyz, GL_POINTS);
  if (!mk.solved.empty()) {
    std::vector<float> line;
    std::vector<uint32_t> idx;
    for (size_t i = 0; i < mk.positions.size() && i < mk.solved.size(); ++i) {
      if ((i < mk.valid.size() && !mk.valid[i]) || !mk.positions[i].allFinite() || !mk.solved[i].allFinite()) continue;
      surface.set("base_color", Vec3(0.15f, 0.62f, 0.35f));
      draw_shape(sphere, sphere_matrix(mk.solved[i], 0.6f * marker_radius));
      idx.push_back(static_cast<uint32_t>(line.size() / 3));
      line.insert(line.end(), {mk.positions[i].x(), mk.positions[i].y(), mk.positions[i].z()});
      idx.push_back(static_cast<uint32_t>(line.size() / 3));
      line.insert(line.end(), {mk.solved[i].x(), mk.solved[i].y(), mk.solved[i].z()});
    }
    if (!idx.empty()) {
      surface.set("model", Mat4(Mat4::Identity()));
      surface.set("unlit", 1);
      surface.set("base_color", Vec3(0.85f, 0.20f, 0.25f));
      gl::glLineWidth(std::max(1.0f, st.height / 320.0f));
      draw_indexed(line, {}, idx, GL_LINES);
      gl::glLineWidth(1.0f);
      surface.set("unlit", 0);
    }
  }

  // Resolve the samples and read back, bottom row first in GL, so flip.
  gl::glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa_fbo);
  gl::glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo);
  gl::glBlitFramebuffer(0, 0, st.width, st.height, 0, 0, st.width, st.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl::glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo);
  Image img(st.width, st.height);
  std::vector<uint8_t> rows(static_cast<size_t>(st.width) * st.height * 3);
  gl::glPixelStorei(GL_PACK_ALIGNMENT, 1);
  gl::glReadPixels(0, 0, st.width, st.height, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
  const GLenum err = gl::glGetError();
  if (err != GL_NO_ERROR) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", err);
    throw EnvironmentError("", std::string("render: OpenGL error ") + code);
  }
  const size_t stride = static_cast<size_t>(st.width) * 3;
  for (int y = 0; y < st.height; ++y)
    std::copy_n(rows.data() + (st.height - 1 - y) * stride, stride, img.rgb.data() + y * stride);

  if (st.marker_labels) {  // names beside the dots, in front of everything
    const int scale = std::max(1, st.height / 360);
    const MarkerFrame& mk = content.markers;
    for (size_t k = 0; k < mk.positions.size() && k < mk.names.size(); ++k) {
      if (k < mk.valid.size() && !mk.valid[k]) continue;
      const Eigen::Vector3f px = project_to_pixel(cam, st.width, st.height, mk.positions[k]);
      if (!(px.z() >= 0 && px.z() <= 1)) continue;
      draw_text(img, static_cast<int>(px.x()) + 4 * scale, static_cast<int>(px.y()) - text_height(scale) / 2,
                mk.names[k], {40, 60, 120}, scale, 0.85f);
    }
  }
  if (!content.caption.empty()) {
    const int scale = std::max(1, st.height / 240);
    const int margin = 4 * scale;
    draw_text(img, margin, st.height - margin - text_height(scale), content.caption, {52, 56, 64}, scale, 0.9f);
  }
  return img;
}

}  // namespace animkit::render
