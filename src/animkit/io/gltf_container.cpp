// The glTF container checks and the confinement of external files (gltf_container.h).
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include "animkit/io/gltf_container.h"

#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/limits.h"
#include "animkit/core/text.h"

namespace animkit::detail {

namespace {

// RFC 3986 percent-decoding ("my%20file.bin"); a malformed escape stays as written.
std::string percent_decode(const std::string& uri) {
  std::string out;
  for (size_t k = 0; k < uri.size(); ++k) {
    auto hex = [](char c) {
      return std::isdigit(static_cast<unsigned char>(c)) ? c - '0'
                                                         : (std::tolower(static_cast<unsigned char>(c)) - 'a' + 10);
    };
    if (uri[k] == '%' && k + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[k + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[k + 2]))) {
      out += static_cast<char>(hex(uri[k + 1]) * 16 + hex(uri[k + 2]));
      k += 2;
    } else {
      out += uri[k];
    }
  }
  return out;
}

// tinygltf's own decoding of a URI (it also reads '+' as a space), to recognise its requests.
std::string tinygltf_decode(const std::string& uri) {
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    auto hex = [](unsigned char c) -> unsigned char {
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      if (c >= 'A' && c <= 'F') return c - 'A' + 10;
      return 0;
    };
    if (uri[i] == '+') {
      out += ' ';
    } else if (uri[i] == '%' && uri.size() > i + 2) {
      out += static_cast<char>((hex(static_cast<unsigned char>(uri[i + 1])) << 4) |
                               hex(static_cast<unsigned char>(uri[i + 2])));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

bool has_scheme(const std::string& uri, std::string* scheme) {
  size_t k = 0;
  while (k < uri.size() &&
         (std::isalnum(static_cast<unsigned char>(uri[k])) || uri[k] == '+' || uri[k] == '-' || uri[k] == '.'))
    ++k;
  if (k < 2 || k >= uri.size() || uri[k] != ':' || !std::isalpha(static_cast<unsigned char>(uri[0])))
    return false;  // "C:" is a drive
  *scheme = uri.substr(0, k);
  return true;
}

bool inside(const std::filesystem::path& p, const std::filesystem::path& dir) {
  auto d = dir.begin(), q = p.begin();
  for (; d != dir.end(); ++d, ++q) {
    if (d->empty()) continue;  // a trailing separator
    if (q == p.end() || *q != *d) return false;
  }
  return true;
}

std::string join_like_tinygltf(const std::string& base, const std::string& rel) {
  if (base.empty()) return rel;
  return base.back() == '/' ? base + rel : base + "/" + rel;
}

// Offsets and lengths as the JSON writes them: tinygltf keeps some in an int (sparse offsets)
// and would wrap 2^32 to 0 or keep -16; both are errors here, with their JSON path.
void check_offsets(const nlohmann::json& j, const std::string& name) {
  auto check = [&](const nlohmann::json& o, const char* key, const std::string& where, uint64_t max) {
    if (!o.is_object()) return;
    auto it = o.find(key);
    if (it == o.end()) return;
    if (!it->is_number_unsigned() || it->get<uint64_t>() > max)
      throw InputError(name, where + "." + key, "must be an integer from 0 to " + std::to_string(max));
  };
  constexpr uint64_t kInt = 0x7FFFFFFF, kSize = uint64_t(1) << 62;
  if (auto a = j.find("accessors"); a != j.end() && a->is_array())
    for (size_t i = 0; i < a->size(); ++i) {
      const auto& acc = (*a)[i];
      const std::string w = idx("accessors", i);
      check(acc, "byteOffset", w, kSize);
      check(acc, "count", w, kSize);
      if (acc.is_object() && acc.contains("sparse") && acc["sparse"].is_object()) {
        const auto& sp = acc["sparse"];
        check(sp, "count", w + ".sparse", kInt);
        for (const char* part : {"indices", "values"})
          if (sp.contains(part)) check(sp[part], "byteOffset", w + ".sparse." + part, kInt);
      }
    }
  if (auto v = j.find("bufferViews"); v != j.end() && v->is_array())
    for (size_t i = 0; i < v->size(); ++i)
      for (const char* key : {"byteOffset", "byteLength", "byteStride"})
        check((*v)[i], key, idx("bufferViews", i), kSize);
  if (auto b = j.find("buffers"); b != j.end() && b->is_array())
    for (size_t i = 0; i < b->size(); ++i) check((*b)[i], "byteLength", idx("buffers", i), kSize);
}

}  // namespace

ExternalFiles resolve_external_files(const unsigned char* json, size_t size, size_t json_offset,
                                     const std::string& name, const std::string& base_dir,
                                     const GltfReadOptions& options) {
  ExternalFiles files;
  files.base_dir = base_dir;
  limits::check_json_structure(json, size, name);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json, json + size);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(name, "byte " + std::to_string(e.byte - 1 + (json_offset)),
                     "not valid JSON: " + user_message(e.what()));
  } catch (const nlohmann::json::exception& e) {  // a number beyond double's range
    throw InputError(name, "JSON", user_message(e.what()));
  }
  if (!j.is_object()) throw InputError(name, "JSON", "the top level is not an object");
  check_offsets(j, name);
  if (auto im = j.find("images"); im != j.end() && im->is_array()) files.image_files.resize(im->size());
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = fs::canonical(base_dir.empty() ? "." : base_dir, ec);
  for (const char* kind : {"buffers", "images"}) {
    auto list = j.find(kind);
    if (list == j.end() || !list->is_array()) continue;
    for (size_t i = 0; i < list->size(); ++i) {
      const auto& item = (*list)[i];
      if (!item.is_object()) continue;
      auto u = item.find("uri");
      if (u == item.end() || !u->is_string()) continue;
      const std::string uri = u->get<std::string>();
      const std::string where = idx(kind, i) + ".uri";
      std::string scheme;
      if (has_scheme(uri, &scheme)) {
        if (scheme == "data") continue;
        throw InputError(name, where,
                         "\"" + uri.substr(0, 200) + "\": animkit reads no \"" + scheme +
                             ":\" URIs (only data: URIs and files beside the glTF; nothing is fetched from a network)");
      }
      const std::string decoded = percent_decode(uri);
      if (decoded.find('\0') != std::string::npos) throw InputError(name, where, "contains a NUL character");
      const fs::path wanted =
          fs::path(decoded).is_absolute() ? fs::path(decoded) : fs::path(base_dir.empty() ? "." : base_dir) / decoded;
      const fs::path real = fs::weakly_canonical(wanted, ec);
      if (!options.allow_external_uris && (ec || dir.empty() || !inside(real, dir)))
        throw InputError(
            name, where,
            "\"" + uri.substr(0, 200) + "\" points outside the folder that holds the glTF (" +
                (dir.empty() ? base_dir : dir.string()) +
                "); animkit reads only files inside it (--allow-external-uris lifts this for trusted files)");
      if (std::string(kind) == "images") {  // pixels are never decoded; the bytes are copied on writing
        files.image_files[i] = real.string();
        continue;
      }
      if (!fs::is_regular_file(real, ec))
        throw InputError(
            name, where,
            "external buffer \"" + uri.substr(0, 200) + "\" not found (looked for " + wanted.string() + ")");
      const uintmax_t file_size = fs::file_size(real, ec);
      auto bl = item.find("byteLength");
      if (bl != item.end() && bl->is_number_unsigned() && !ec && bl->get<uint64_t>() != file_size)
        throw InputError(name, idx(kind, i) + ".byteLength",
                         std::to_string(bl->get<uint64_t>()) + " but the file \"" + uri.substr(0, 200) + "\" has " +
                             std::to_string(file_size) + " bytes");
      files.by_request[join_like_tinygltf(base_dir, tinygltf_decode(uri))] = real.string();
      files.bytes += ec ? 0 : static_cast<size_t>(file_size);
    }
  }
  files.json = std::move(j);
  return files;
}

// tinygltf's file-system hooks: only the files resolve_external_files() admitted exist.
namespace {
bool fs_exists(const std::string& path, void* user) {
  return static_cast<const ExternalFiles*>(user)->by_request.count(path) > 0;
}
std::string fs_expand(const std::string& path, void*) { return path; }  // no ~ or $VAR expansion
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  const auto& files = static_cast<const ExternalFiles*>(user)->by_request;
  auto it = files.find(path);
  if (it == files.end()) {
    if (err) *err = "not admitted";
    return false;
  }
  *out = read_file_bytes(it->second);
  return true;
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "animkit's reader writes no files";
  return false;
}

}  // namespace

tinygltf::FsCallbacks admitted_file_callbacks(ExternalFiles* files) {
  return tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, files};
}

// GLB header and chunk headers (glTF 2.0 §4.4), checked here so that a corrupt container is
// reported at its byte offset; tinygltf only says "Invalid glTF binary" (or accepts version 1).
void check_glb_chunks(const unsigned char* bytes, uint32_t declared, const std::string& name) {
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, bytes + at, 4);
    return v;
  };
  if (u32(4) != 2) throw InputError(name, "byte 4", "GLB version " + std::to_string(u32(4)) + ", expected 2");
  if (declared < 20)
    throw InputError(name, "byte 8",
                     "header declares " + std::to_string(declared) +
                         " bytes, less than the 20 of the header and first chunk header");
  const uint32_t json_length = u32(12);
  if (json_length > declared - 20)
    throw InputError(name, "byte 12",
                     "JSON chunk length " + std::to_string(json_length) + " exceeds the " +
                         std::to_string(declared - 20) + " bytes after its header");
  if (u32(16) != 0x4E4F534Au) throw InputError(name, "byte 16", "the first chunk is not the JSON chunk");
  const size_t bin = 20 + static_cast<size_t>(json_length);
  if (bin + 8 <= declared && u32(bin) > declared - bin - 8)
    throw InputError(name, "byte " + std::to_string(bin),
                     "BIN chunk length " + std::to_string(u32(bin)) + " exceeds the " +
                         std::to_string(declared - bin - 8) + " bytes after its header");
}

}  // namespace animkit::detail
