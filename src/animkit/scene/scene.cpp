#include "animkit/scene/scene.h"

#include <charconv>

#include "animkit/core/error.h"
#include "animkit/core/limits.h"

namespace animkit {

void Scene::build_skeleton() {
  const int n = static_cast<int>(nodes.size());
  std::vector<std::vector<int>> children(n);
  std::vector<int> roots;
  for (int i = 0; i < n; ++i) {
    const int p = nodes[i].parent;
    if (p < -1 || p >= n) throw InputError(source, "nodes[" + std::to_string(i) + "]", "parent index out of range");
    (p < 0 ? roots : children[p]).push_back(i);
  }
  skeleton = Skeleton();
  joint_of_node.assign(n, -1);
  node_of_joint.clear();
  // Files that already list parents first keep their order (joint j = node j); otherwise
  // breadth-first from the roots, roots and children in file order, which is stable.
  bool parent_first = true;
  for (int i = 0; i < n; ++i) parent_first &= nodes[i].parent < i;
  std::vector<int> queue, depth(n, 0);
  if (parent_first)
    for (int i = 0; i < n; ++i) queue.push_back(i);
  else
    queue = roots;
  for (size_t q = 0; q < queue.size(); ++q) {
    const int i = queue[q];
    const int parent_joint = nodes[i].parent < 0 ? -1 : joint_of_node[nodes[i].parent];
    // Recursive walks over the hierarchy (writers, renderers, users' code) stay bounded.
    depth[i] = nodes[i].parent < 0 ? 1 : depth[nodes[i].parent] + 1;
    if (depth[i] > limits::kMaxHierarchyDepth)
      throw InputError(source, "nodes[" + std::to_string(i) + "]",
                       "the hierarchy nests deeper than " + std::to_string(limits::kMaxHierarchyDepth) +
                           " levels (animkit's limit)");
    joint_of_node[i] = skeleton.add_joint(nodes[i].name, parent_joint, nodes[i].local);
    node_of_joint.push_back(i);
    if (!parent_first)
      for (int c : children[i]) queue.push_back(c);
  }
  if (static_cast<int>(queue.size()) != n) {
    for (int i = 0; i < n; ++i)
      if (joint_of_node[i] < 0)
        throw InputError(source, "nodes[" + std::to_string(i) + "]", "node hierarchy has a cycle");
  }
}

int Scene::find_clip(const std::string& key) const {
  for (size_t i = 0; i < clips.size(); ++i)
    if (clips[i].name == key) return static_cast<int>(i);
  int index = -1;
  auto [ptr, ec] = std::from_chars(key.data(), key.data() + key.size(), index);
  if (ec == std::errc() && ptr == key.data() + key.size() && index >= 0 && index < static_cast<int>(clips.size()))
    return index;
  std::string names;
  for (size_t i = 0; i < clips.size(); ++i) names += (i ? ", " : "") + std::to_string(i) + " \"" + clips[i].name + "\"";
  throw InputError(
      source, "--clip " + key,
      clips.empty() ? "the file has no animations" : "no clip with that name or index; the file has: " + names);
}

}  // namespace animkit
