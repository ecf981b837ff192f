#pragma once
// The joints below a joint, for re-posing after it turns (private to procedural).
#include <vector>

namespace animkit::procedural::detail {

/// Children lists of a skeleton (`parents[j] < j`).
inline std::vector<std::vector<int>> children_of(const std::vector<int>& parents) {
  std::vector<std::vector<int>> children(parents.size());
  for (size_t j = 0; j < parents.size(); ++j)
    if (parents[j] >= 0) children[parents[j]].push_back(static_cast<int>(j));
  return children;
}

/// Appends the joints below `joint` to `out`, parents before children, not entering the joints
/// `stop` marks (nullptr: none): each joint is visited once, so building every bone's list
/// costs the size of the skeleton, not its square.
inline void append_below(const std::vector<std::vector<int>>& children, int joint, const std::vector<char>* stop,
                         std::vector<int>& out) {
  std::vector<int> stack(children[joint].rbegin(), children[joint].rend());
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    if (stop && (*stop)[j]) continue;
    out.push_back(j);
    stack.insert(stack.end(), children[j].rbegin(), children[j].rend());
  }
}

}  // namespace animkit::procedural::detail
