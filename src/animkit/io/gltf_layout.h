#pragma once
// The binary side of writing glTF (private to io): the bytes of every bufferView the output
// will hold — ranges of the source's buffers, or data made by the writer — the accessors made
// over them, the removal of what nothing references any more, and the container (.glb, or
// .gltf with one data-URI buffer).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace animkit {
struct GltfSource;
}

namespace animkit::detail {

class GltfLayout {
 public:
  /// `doc` is the output document; its bufferViews (if any) are the source's, whose bytes are
  /// taken from `source` (which must outlive this). Errors name `source_name` for the source's
  /// own faults and `path` for what cannot be written.
  GltfLayout(nlohmann::json& doc, const GltfSource* source, std::string source_name, std::string path);

  /// A new bufferView holding `bytes` (target 0: none).
  int add_view(std::vector<unsigned char> bytes, int target);
  /// A new accessor over a new bufferView.
  int add_accessor(const void* data, size_t bytes, size_t count, int component_type, const char* type, int target);
  /// The same for floats, each checked finite (an InputError naming the accessor otherwise);
  /// with min/max when `bounds` (required for POSITION and animation inputs).
  int add_floats(const float* data, size_t count, int components, const char* type, int target, bool bounds);

  /// Every float the kept source accessors hold must be finite (exit 0 means every number
  /// written is finite): an InputError naming the source's accessor otherwise.
  void check_source_floats() const;
  /// Removes the accessors and bufferViews that the source's meshes, skins, animations and
  /// images referenced and the output's no longer do (a replaced animation's keys), renumbering
  /// the references. Done only when every extension in use is one whose references are known;
  /// otherwise everything is kept (unreferenced data is valid glTF).
  void drop_unreferenced();
  /// Writes the file (.glb or .gltf by `path`), all bufferViews laid out in one buffer.
  void write();

 private:
  struct View {
    const unsigned char* data = nullptr;
    size_t size = 0;
    std::vector<unsigned char> owned;
  };
  nlohmann::json& doc_;
  const GltfSource* source_;
  std::string source_name_, path_;
  std::vector<View> views_;  // parallel to doc_["bufferViews"]
};

/// Standard base64 (RFC 4648), for a .gltf's data URI.
std::string base64(const unsigned char* data, size_t size);
/// Its inverse; InputError(file, where) for a character outside the alphabet.
std::vector<unsigned char> base64_decode(const std::string& text, const std::string& file, const std::string& where);

}  // namespace animkit::detail
