#include "animkit/blend/layers.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "animkit/blend/additive.h"
#include "animkit/core/error.h"
#include "animkit/core/text.h"

namespace animkit::blend {

Layer parse_layer(const std::string& text, const Scene& scene, const std::string& option) {
  Layer layer;
  std::string rest = text;
  const std::string where = option + " " + quoted_token(text);
  if (rest.size() >= 9 && rest.ends_with(":additive")) {
    layer.additive = true;
    rest.resize(rest.size() - 9);
  }
  std::string mask;
  if (const size_t m = rest.find(":mask="); m != std::string::npos) {
    mask = rest.substr(m + 6);
    rest.resize(m);
    if (mask.empty()) throw InputError("", where, "mask= names no joint");
  }
  // CLIP[:WEIGHT]: the weight is the part after the last ':' when it reads as a number.
  if (const size_t c = rest.rfind(':'); c != std::string::npos) {
    const std::string w = rest.substr(c + 1);
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (!w.empty() && end == w.c_str() + w.size()) {
      if (!std::isfinite(v) || v < 0 || v > 1e6)
        throw InputError("", where, "the weight must be a finite number from 0 to 1e6");
      layer.weight = static_cast<float>(v);
      rest.resize(c);
    }
  }
  if (rest.empty()) throw InputError("", where, "names no clip (CLIP[:WEIGHT][:mask=JOINT,...][:additive])");
  layer.clip = scene.find_clip(rest);
  if (!mask.empty()) {
    const Skeleton& s = scene.skeleton;
    std::vector<char> root(s.size(), 0);
    size_t start = 0;
    while (start <= mask.size()) {
      const size_t comma = std::min(mask.find(',', start), mask.size());
      const std::string name = mask.substr(start, comma - start);
      const int j = s.find(name);
      if (j < 0) throw InputError(scene.source, where, unknown_name_message("joint", name, s.names));
      root[j] = 1;
      start = comma + 1;
    }
    layer.mask.assign(s.size(), 0.0f);
    for (int j = 0; j < s.size(); ++j)  // parents first: a joint is in when it or its parent is
      layer.mask[j] = root[j] || (s.parents[j] >= 0 && layer.mask[s.parents[j]] > 0) ? 1.0f : 0.0f;
  }
  return layer;
}

LayerBlend::LayerBlend(const Scene& scene, std::vector<Layer> layers, RotationBlend rotation, float threshold)
    : scene_(&scene), layers_(std::move(layers)), rotation_(rotation), threshold_(threshold) {
  const size_t n = scene.skeleton.size();
  if (layers_.empty()) throw InputError(scene.source, "layers", "no layer to blend");
  if (std::all_of(layers_.begin(), layers_.end(), [](const Layer& l) { return l.additive; }))
    throw InputError(scene.source, "layers", "every layer is additive: an additive layer needs a layer under it");
  additive_clips_.resize(layers_.size());
  cursors_.resize(layers_.size());
  weights_.resize(n);
  for (size_t i = 0; i < layers_.size(); ++i) {
    const Layer& l = layers_[i];
    if (l.clip < 0 || static_cast<size_t>(l.clip) >= scene.clips.size())
      throw InputError(scene.source, "layers", "a layer names a clip the scene does not have");
    if (!l.mask.empty() && l.mask.size() != n) throw InputError(scene.source, "layers", "a mask of the wrong size");
    const Clip& clip = scene.clips[l.clip];
    if (l.additive) additive_clips_[i] = make_additive(clip, reference_pose(scene.skeleton, clip, clip.start_time()));
  }
  if (rotation_ == RotationBlend::Nlerp) {
    soa_poses_.resize(layers_.size());
    to_soa(scene.skeleton.rest, soa_rest_);
    soa_identity_.resize(n);
    soa_out_.resize(n);
    for (size_t i = 0; i < layers_.size(); ++i) {
      soa_poses_[i].resize(n);
      const SoaBlendingLayer b{&soa_poses_[i], layers_[i].weight, layers_[i].mask};
      (layers_[i].additive ? soa_additive_ : soa_normal_).push_back(b);
    }
    return;
  }
  poses_.resize(layers_.size());
  for (size_t i = 0; i < layers_.size(); ++i) {
    poses_[i].resize(n);
    const BlendingLayer b{poses_[i], layers_[i].weight, layers_[i].mask};
    (layers_[i].additive ? additive_ : normal_).push_back(b);
  }
}

void LayerBlend::pose_at(float t, std::span<Transform> out) {
  const Skeleton& s = scene_->skeleton;
  const auto clip_of = [&](size_t i) -> const Clip& {
    return layers_[i].additive ? additive_clips_[i] : scene_->clips[layers_[i].clip];
  };
  if (rotation_ == RotationBlend::Nlerp) {
    for (size_t i = 0; i < layers_.size(); ++i) {
      copy_pose(layers_[i].additive ? soa_identity_ : soa_rest_, soa_poses_[i]);
      sample_clip(clip_of(i), t, Extrapolation::Loop, cursors_[i], soa_poses_[i], weights_);
    }
    SoaBlendingJob job;
    job.layers = soa_normal_;
    job.additive_layers = soa_additive_;
    job.rest = &soa_rest_;
    job.threshold = threshold_;
    job.context = &context_;
    job.output = &soa_out_;
    if (!job.run() || out.size() != s.rest.size())
      throw InputError(scene_->source, "layers", "the layers do not fit the skeleton");
    from_soa(soa_out_, out);
    return;
  }
  for (size_t i = 0; i < layers_.size(); ++i) {
    if (layers_[i].additive)
      std::fill(poses_[i].begin(), poses_[i].end(), Transform{});
    else
      std::copy(s.rest.begin(), s.rest.end(), poses_[i].begin());
    sample_clip(clip_of(i), t, Extrapolation::Loop, cursors_[i], poses_[i], weights_);
  }
  BlendingJob job;
  job.layers = normal_;
  job.additive_layers = additive_;
  job.rest = s.rest;
  job.threshold = threshold_;
  job.rotation = rotation_;
  job.context = &context_;
  job.output = out;
  if (!job.run()) throw InputError(scene_->source, "layers", "the layers do not fit the skeleton");
}

Clip LayerBlend::bake(double fps, double duration, const std::string& name) {
  const Skeleton& s = scene_->skeleton;
  const Clip& first = scene_->clips[layers_[0].clip];
  if (!(fps > 0)) fps = first.sample_period > 0 ? 1 / first.sample_period : 30;
  if (!(duration > 0)) {
    duration = 0;
    for (const Layer& l : layers_)
      if (!l.additive) duration = std::max<double>(duration, scene_->clips[l.clip].duration());
  }
  const long frames = std::max(1L, std::lround(duration * fps) + 1);
  // Which joint paths any layer animates.
  std::vector<std::array<char, 3>> driven(s.size(), {0, 0, 0});
  for (const Layer& l : layers_)
    for (const Track& tr : scene_->clips[l.clip].tracks)
      if (tr.path != TrackPath::Weights && tr.target >= 0 && tr.target < s.size())
        driven[tr.target][static_cast<int>(tr.path)] = 1;
  size_t paths = 0;
  for (const auto& d : driven) paths += d[0] + d[1] + d[2];
  // The baked keys in memory: at most 64 million (a quarter of a GiB of floats per component).
  if (static_cast<double>(frames) * std::max<size_t>(paths, 1) > 64e6)
    throw InputError(scene_->source, "layers",
                     std::to_string(frames) + " frames of " + std::to_string(paths) +
                         " tracks is more than 64 million keys to bake: lower --fps or --duration");
  Clip out;
  out.name = name;
  out.sample_period = 1 / fps;
  std::vector<std::array<int, 3>> track(s.size(), {-1, -1, -1});
  for (int j = 0; j < s.size(); ++j)
    for (int p = 0; p < 3; ++p)
      if (driven[j][p]) {
        Track tr;
        tr.target = j;
        tr.path = static_cast<TrackPath>(p);
        tr.width = p == 1 ? 4 : 3;
        tr.times.reserve(frames);
        tr.values.reserve(frames * tr.width);
        track[j][p] = static_cast<int>(out.tracks.size());
        out.tracks.push_back(std::move(tr));
      }
  std::vector<Transform> pose(s.size());
  for (long f = 0; f < frames; ++f) {
    const float t = static_cast<float>(f / fps);
    pose_at(t, pose);
    for (int j = 0; j < s.size(); ++j)
      for (int p = 0; p < 3; ++p) {
        if (track[j][p] < 0) continue;
        Track& tr = out.tracks[track[j][p]];
        tr.times.push_back(t);
        if (p == 0) tr.values.insert(tr.values.end(), pose[j].translation.data(), pose[j].translation.data() + 3);
        if (p == 2) tr.values.insert(tr.values.end(), pose[j].scale.data(), pose[j].scale.data() + 3);
        if (p == 1) {
          Quat q = pose[j].rotation;
          if (f > 0) {
            const float* prev = &tr.values[tr.values.size() - 4];
            if (prev[0] * q.x() + prev[1] * q.y() + prev[2] * q.z() + prev[3] * q.w() < 0) q.coeffs() = -q.coeffs();
          }
          tr.values.insert(tr.values.end(), {q.x(), q.y(), q.z(), q.w()});
        }
      }
  }
  // Times must increase strictly: a rate so high that float times repeat is refused.
  for (const Track& tr : out.tracks)
    for (size_t k = 1; k < tr.times.size(); ++k)
      if (!(tr.times[k] > tr.times[k - 1]))
        throw InputError(scene_->source, "layers", "the frame rate is too high for the duration in single precision");
  return out;
}

Clip LayerBlend::snapshot(float t, const std::string& name) {
  const Skeleton& s = scene_->skeleton;
  std::vector<Transform> pose(s.size());
  pose_at(t, pose);
  Clip out;
  out.name = name;
  for (int j = 0; j < s.size(); ++j) {
    const Transform& p = pose[j];
    out.tracks.push_back({j, TrackPath::Translation, Interpolation::Linear, 3, {t},
                          {p.translation.x(), p.translation.y(), p.translation.z()}});
    out.tracks.push_back({j, TrackPath::Rotation, Interpolation::Linear, 4, {t},
                          {p.rotation.x(), p.rotation.y(), p.rotation.z(), p.rotation.w()}});
    out.tracks.push_back({j, TrackPath::Scale, Interpolation::Linear, 3, {t}, {p.scale.x(), p.scale.y(), p.scale.z()}});
  }
  return out;
}

}  // namespace animkit::blend
