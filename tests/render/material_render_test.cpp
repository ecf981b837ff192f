// Materials as a glTF viewer draws them: base colour factor, baseColorTexture through TEXCOORD_0
// (sRGB), COLOR_0, alpha MASK and BLEND, single- and double-sided; and real assets drawn in the
// colours of their textures, not animkit's clay.
#include <gtest/gtest.h>

#include <cstring>

#include "animkit/io/load.h"
#include "animkit/render/clip_video.h"
#include "animkit/render/image.h"
#include "test_support.h"

namespace animkit {
namespace {

using nlohmann::json;
using test::TempDir;

// A unit quad facing +Z (two triangles), UVs with v = 0 at the top as glTF has them.
json quad_gltf(const json& material, const std::vector<unsigned char>& png, bool colors = false) {
  const std::vector<float> pos = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0}, uv = {0, 1, 1, 1, 1, 0, 0, 0},
                           rgba = {0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1};
  const std::vector<uint16_t> idx = {0, 1, 2, 0, 2, 3};
  std::vector<unsigned char> bin(48 + 32 + 64 + 12);
  std::memcpy(bin.data(), pos.data(), 48);
  std::memcpy(bin.data() + 48, uv.data(), 32);
  std::memcpy(bin.data() + 80, rgba.data(), 64);
  std::memcpy(bin.data() + 144, idx.data(), 12);
  const size_t img_at = (bin.size() + 3) / 4 * 4;
  bin.resize(img_at);
  bin.insert(bin.end(), png.begin(), png.end());
  json attrs = {{"POSITION", 0}, {"TEXCOORD_0", 1}};
  if (colors) attrs["COLOR_0"] = 2;
  json j = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"meshes", {{{"primitives", {{{"attributes", attrs}, {"indices", 3}, {"material", 0}}}}}}},
      {"materials", {material}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}, {"min", {-1, -1, 0}}, {"max", {1, 1, 0}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
        {{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC4"}},
        {{"bufferView", 3}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteLength", 48}},
        {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 32}},
        {{"buffer", 0}, {"byteOffset", 80}, {"byteLength", 64}},
        {{"buffer", 0}, {"byteOffset", 144}, {"byteLength", 12}},
        {{"buffer", 0}, {"byteOffset", img_at}, {"byteLength", png.size()}}}},
      {"buffers", {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + test::base64_encode(bin)}}}}};
  if (!png.empty()) {
    j["images"] = {{{"bufferView", 4}, {"mimeType", "image/png"}}};
    j["samplers"] = {{{"magFilter", 9728}, {"minFilter", 9728}}};  // NEAREST: crisp quadrants
    j["textures"] = {{{"source", 0}, {"sampler", 0}}};
  }
  return j;
}

// 2×2 texture: red, green / blue, white (top row first).
std::vector<unsigned char> checker_png() {
  render::Image im(2, 2);
  im.set(0, 0, {255, 0, 0});
  im.set(1, 0, {0, 255, 0});
  im.set(0, 1, {0, 0, 255});
  im.set(1, 1, {255, 255, 255});
  return render::encode_png(im);
}

render::Image draw(const json& gltf, bool back = false) {
  TempDir dir;
  test::write_json(dir.file("q.gltf"), gltf);
  const Scene s = load_scene(dir.file("q.gltf"));
  render::ClipVideoOptions o;
  o.width = o.height = 64;
  o.ground = false;
  o.caption = false;
  render::Camera cam;
  cam.eye = Vec3(0, 0, back ? -6.0f : 6.0f);  // the quad spans the middle 62 % of the view
  cam.target = Vec3::Zero();
  o.camera = cam;
  return render::render_still(s, nullptr, o);
}

bool dominant(render::Rgb c, int channel) {
  const int v[3] = {c.r, c.g, c.b};
  for (int k = 0; k < 3; ++k)
    if (k != channel && !(v[channel] > 2 * v[k] + 20)) return false;
  return true;
}

TEST(MaterialRender, BaseColourTextureSampledThroughTexcoord0) {
  const render::Image im = draw(quad_gltf({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}, checker_png()));
  EXPECT_TRUE(dominant(im.pixel(24, 24), 0)) << "top left is red";
  EXPECT_TRUE(dominant(im.pixel(40, 24), 1)) << "top right is green";
  EXPECT_TRUE(dominant(im.pixel(24, 40), 2)) << "bottom left is blue";
  const render::Rgb w = im.pixel(40, 40);
  EXPECT_GT(std::min({w.r, w.g, w.b}), 150) << "bottom right is white";
}

TEST(MaterialRender, FactorAndVertexColoursMultiply) {
  const render::Image blue = draw(quad_gltf({{"pbrMetallicRoughness", {{"baseColorFactor", {0, 0, 1, 1}}}}}, {}));
  EXPECT_TRUE(dominant(blue.pixel(32, 32), 2));
  const render::Image green = draw(quad_gltf({{"pbrMetallicRoughness", json::object()}}, {}, true));
  EXPECT_TRUE(dominant(green.pixel(32, 32), 1));
}

TEST(MaterialRender, AlphaMaskDiscardsAndBlendMixes) {
  const render::Image empty = draw(quad_gltf({{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0, 0.2}}}}, {"alphaMode", "MASK"}}, {}));
  const render::Image opaque = draw(quad_gltf({{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0, 0.2}}}}}, {}));
  const render::Image blend = draw(quad_gltf({{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0, 0.5}}}}, {"alphaMode", "BLEND"}}, {}));
  // MASK below the cutoff: the background shows (as where a single-sided quad is seen from behind).
  const render::Image none = draw(quad_gltf({{"pbrMetallicRoughness", json::object()}}, {}), true);
  const render::Rgb bg = none.pixel(32, 32), masked = empty.pixel(32, 32);
  EXPECT_LE(std::abs(masked.r - bg.r) + std::abs(masked.g - bg.g) + std::abs(masked.b - bg.b), 6);
  // OPAQUE ignores the alpha: red.
  EXPECT_TRUE(dominant(opaque.pixel(32, 32), 0));
  // BLEND at 0.5: between the red surface and the background.
  const render::Rgb b = blend.pixel(32, 32), o = opaque.pixel(32, 32);
  EXPECT_GT(b.g, o.g + 30);
  EXPECT_GT(b.r, b.g);
}

TEST(MaterialRender, SingleSidedSurfacesShowTheirFrontOnly) {
  const json red = {{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0, 1}}}}};
  json both = red;
  both["doubleSided"] = true;
  const render::Image front = draw(quad_gltf(red, {})), back = draw(quad_gltf(red, {}), true),
                      back2 = draw(quad_gltf(both, {}), true);
  EXPECT_TRUE(dominant(front.pixel(32, 32), 0));
  EXPECT_FALSE(dominant(back.pixel(32, 32), 0)) << "culled from behind";
  EXPECT_TRUE(dominant(back2.pixel(32, 32), 0)) << "double-sided: seen from behind too";
}

// CesiumMan and the Fox wear textures: the character's pixels take the texture's colours (the
// Fox is orange, CesiumMan mostly blue-grey), not the clay of an untextured render.
TEST(MaterialRender, TexturedAssetsTakeTheirTexturesColours) {
  for (const char* name : {"Fox.glb", "CesiumMan.glb"}) {
    SCOPED_TRACE(name);
    const Scene s = load_scene(test::gltf_asset(name));
    render::ClipVideoOptions o;
    o.width = 160;
    o.height = 120;
    o.caption = false;
    o.ground = false;
    const render::Image textured = render::render_still(s, s.clips.empty() ? nullptr : &s.clips[0], o);
    Scene plain = s;
    for (Mesh& m : plain.meshes)
      for (Primitive& p : m.primitives) p.material = -1;
    const render::Image clay = render::render_still(plain, plain.clips.empty() ? nullptr : &plain.clips[0], o);
    double sum[3] = {0, 0, 0};
    int n = 0, differ = 0;
    for (int y = 0; y < o.height; ++y)
      for (int x = 0; x < o.width; ++x) {
        const render::Rgb c = clay.pixel(x, y), t = textured.pixel(x, y);
        const bool character = std::abs(c.r - c.b) > 12;  // the clay is warm; the background grey
        if (!character) continue;
        ++n;
        differ += std::abs(c.r - t.r) + std::abs(c.g - t.g) + std::abs(c.b - t.b) > 40;
        sum[0] += t.r, sum[1] += t.g, sum[2] += t.b;
      }
    ASSERT_GT(n, 200);
    EXPECT_GT(differ, n / 2) << "most of the character changes colour";
    if (std::string(name) == "Fox.glb") EXPECT_GT(sum[0], 1.3 * sum[2]) << "orange";
    else EXPECT_GT(sum[2], sum[0]) << "blue-grey";
  }
}

}  // namespace
}  // namespace animkit
