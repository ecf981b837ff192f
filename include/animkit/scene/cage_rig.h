#pragma once
// Cage rigs: mesh instances that follow a posed cage (Scene::cages). The cage is an ordinary
// mesh of the scene, so a clip animates it the way glTF animates any mesh — keyframed cage
// positions are morph targets with one-hot weight keys, and a skinned cage follows its
// skeleton — and pose_scene() then moves every bound mesh vertex as v = Σ w_j(v) c_j.
#include <string>
#include <vector>

#include "animkit/deform/cage_deformer.h"
#include "animkit/scene/scene.h"

namespace animkit {

/// What bind_cages() computes once per binding: the rest cage and the mesh's coordinates in it.
struct BoundCage {
  CagePoints rest_cage;                  ///< world space, the cage posed at the rest pose
  CageFaces faces;                       ///< the cage primitive's triangles
  std::vector<CageWeightsF> primitives;  ///< one per primitive of the bound mesh
};

/// Checks every binding of `scene` (InputError naming scene.source and "nodes[i].extras.animkit_cage"
/// for a missing or invalid cage, a skinned or morphed bound mesh, a cage that is not one
/// closed, outward-oriented triangle primitive, or — Green — a vertex outside the cage), then
/// computes the coordinates of the bound meshes' rest world positions in the rest cage.
/// `threads` 0: every hardware thread. Call it once after building or loading a scene
/// (load_scene() does); pose_scene() needs it.
void bind_cages(Scene& scene, int threads = 0);

/// Index of the binding that deforms node `node`, or -1.
int cage_binding_of(const Scene& scene, int node);
/// True if node `node`'s mesh serves as a cage (renderers hide it by default).
bool is_cage_node(const Scene& scene, int node);

/// Builds a cage rig: `mesh` (positions, triangles) deformed by `cage` (rest positions and
/// faces), with one morph target per key cage and a clip named `clip_name` whose LINEAR
/// weight keys make the cage pass through key k at key_times[k] (one-hot weights, so the cage
/// is exactly the keyed positions there and their linear blend between). The result is
/// bound (bind_cages) and round-trips through glTF.
Scene make_cage_rig(const Points& mesh_positions, const std::vector<uint32_t>& mesh_triangles, const CagePoints& cage,
                    const CageFaces& faces, CageMethod method, const std::vector<float>& key_times,
                    const std::vector<CagePoints>& key_cages, const std::string& clip_name = "cage", int threads = 0);

}  // namespace animkit
