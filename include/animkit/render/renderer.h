#pragma once
// The headless renderer: draws one frame (shaded triangle meshes with depth testing, optional
// wireframe, a ground grid with contact shading, bones and joints, marker dots and marker →
// solved lines, a caption) into an Image, with no display. It runs on Mesa's OSMesa
// (software, llvmpipe), which gives the same pixels on every run on the same machine and Mesa
// version (see docs/PERFORMANCE.md, "Rendering").
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "animkit/core/transform.h"
#include "animkit/render/camera.h"
#include "animkit/render/image.h"
#include "animkit/render/texture.h"

namespace animkit::render {

/// A triangle mesh in world space, viewed in place (nothing is copied until drawing).
struct MeshView {
  std::span<const float> positions;   ///< vertex_count × 3
  std::span<const float> normals;     ///< vertex_count × 3, or empty: smooth normals are computed
  std::span<const uint32_t> indices;  ///< 3 per triangle
  bool edges_only = false;            ///< drawn as its edges alone (a cage around a mesh)
  /// Its glTF material (base colour, alpha mode, sides), or nullptr: animkit's clay.
  const Material* material = nullptr;
  const TextureImage* texture = nullptr;  ///< the material's base colour texture, decoded
  std::span<const float> texcoords;       ///< vertex_count × 2 (needed by `texture`), or empty
  std::span<const float> colors;          ///< vertex_count × 4 linear RGBA (COLOR_0), or empty
};

/// Marker positions of one frame. `valid[i]` false: a gap (nothing drawn). `solved`, when not
/// empty (same size as positions), is where a solver put each marker: drawn as a line from the
/// marker to it, coloured by its length.
struct MarkerFrame {
  std::vector<std::string> names;
  std::vector<Vec3> positions;
  std::vector<bool> valid;
  std::vector<Vec3> solved;
};

struct Bone {
  Vec3 head, tail;  ///< the joint and its child joint
};

/// Everything drawn in one frame.
struct FrameContent {
  std::vector<MeshView> meshes;
  std::vector<Bone> bones;
  std::vector<Vec3> joints;
  MarkerFrame markers;
  std::string caption;  ///< drawn bottom-left, e.g. "Walk  frame 3/30  t = 0.100 s"
};

struct RenderSettings {
  int width = 640, height = 480;
  Camera camera;
  Ground ground;
  bool draw_ground = true;
  bool wireframe = false;          ///< mesh edges over the shaded surface
  bool skeleton_in_front = true;   ///< bones and markers drawn over the meshes (x-ray)
  bool marker_labels = false;      ///< each valid marker's name drawn beside it
  Rgb material = {196, 184, 172};  ///< base colour of meshes (a soft clay)
  int samples = 4;                 ///< multisampling (1 = off)
};

/// Largest accepted image side; larger sizes are an InputError.
inline constexpr int kMaxImageSide = 8192;
/// Throws InputError(where) unless 1 <= width, height <= kMaxImageSide.
void validate_image_size(int width, int height, const std::string& where = "size");
/// Parses "WxH" ("640x480"); throws InputError(where) for malformed, zero or huge sizes.
std::pair<int, int> parse_image_size(const std::string& text, const std::string& where = "--size");

/// Owns an offscreen GL context and its buffers; reusable across frames and sizes. One per
/// thread (GL contexts are per thread). Throws InputError if no context can be created.
class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders one frame. Throws InputError for a bad size or a GL failure.
  Image render(const FrameContent& content, const RenderSettings& settings);
  /// The GL renderer string ("llvmpipe (LLVM 15.0.6, 256 bits)").
  std::string gl_renderer() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Smooth per-vertex normals (area-weighted face normals), vertex_count × 3.
std::vector<float> smooth_normals(std::span<const float> positions, std::span<const uint32_t> indices);

}  // namespace animkit::render
