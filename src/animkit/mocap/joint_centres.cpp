#include "animkit/mocap/joint_centres.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace animkit::mocap {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<int> spaced_frames(int first, int last, int count) {
  std::vector<int> frames;
  const int n = last - first + 1;
  if (n <= 0) return frames;
  count = std::min(count, n);
  for (int k = 0; k < count; ++k)
    frames.push_back(first + static_cast<int>(std::llround(double(k) * (n - 1) / std::max(1, count - 1))));
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

// A point a cluster is made of: a marker's column or a centre found earlier.
struct PointRef {
  int column = -1, centre = -1;
};

class Points {
 public:
  Points(const MarkerTrajectories& m, const std::vector<JointCentre>& centres) : m_(m), centres_(centres) {}
  std::optional<Eigen::Vector3d> at(const PointRef& p, int f) const {
    if (p.column >= 0) {
      if (!m_.valid(f, p.column)) return std::nullopt;
      return m_.at(f, p.column);
    }
    const JointCentre& c = centres_[p.centre];
    if (!c.valid(f)) return std::nullopt;
    return Eigen::Vector3d(c.positions.row(f).transpose());
  }

 private:
  const MarkerTrajectories& m_;
  const std::vector<JointCentre>& centres_;
};

// A rigid cluster's pose per frame: the rigid map from its reference shape (its points in the
// cluster's own frame) onto the points seen, where three or more are.
struct Cluster {
  std::vector<PointRef> points;
  std::vector<Eigen::Vector3d> shape;                 // per point, in the cluster frame
  std::vector<std::optional<Eigen::Isometry3d>> pose;  // per frame of the take
};

std::optional<Eigen::Isometry3d> fit_pose(const Cluster& c, const Points& pts, int f, double min_extent) {
  Eigen::Matrix3Xd src(3, c.points.size()), dst(3, c.points.size());
  int n = 0;
  for (size_t k = 0; k < c.points.size(); ++k)
    if (const auto x = pts.at(c.points[k], f)) {
      src.col(n) = c.shape[k];
      dst.col(n) = *x;
      ++n;
    }
  if (n < 3) return std::nullopt;
  src.conservativeResize(3, n);
  dst.conservativeResize(3, n);
  // Three points nearly in a line leave the turn about that line unknown.
  const Eigen::Matrix3Xd centred = src.colwise() - src.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred);
  if (svd.singularValues()(1) < min_extent) return std::nullopt;
  Eigen::Isometry3d T;
  T.matrix() = Eigen::umeyama(src, dst, false);
  return T;
}

// The cluster's shape: its points at the frame where most are seen, then once more as the
// mean of each point in the cluster frame over every frame (every point seen somewhere gets a
// place), and the poses fitted to that.
bool build_cluster(Cluster& c, const Points& pts, int frames, const std::vector<int>& sample, double min_extent) {
  const size_t np = c.points.size();
  if (np < 3) return false;
  int best = -1, best_count = 2;
  for (int f : sample) {
    int n = 0;
    for (const PointRef& p : c.points) n += pts.at(p, f).has_value();
    if (n > best_count) best = f, best_count = n;
    if (n == static_cast<int>(np)) break;
  }
  if (best < 0) return false;
  c.shape.assign(np, Eigen::Vector3d::Zero());
  std::vector<char> placed(np, 0);
  for (size_t k = 0; k < np; ++k)
    if (const auto x = pts.at(c.points[k], best)) c.shape[k] = *x, placed[k] = 1;
  for (int pass = 0; pass < 2; ++pass) {
    // Fit with the placed points only, then average every point's position in the cluster frame.
    Cluster placed_only;
    for (size_t k = 0; k < np; ++k)
      if (placed[k]) placed_only.points.push_back(c.points[k]), placed_only.shape.push_back(c.shape[k]);
    std::vector<Eigen::Vector3d> sum(np, Eigen::Vector3d::Zero());
    std::vector<int> seen(np, 0);
    for (int f : sample)
      if (const auto T = fit_pose(placed_only, pts, f, min_extent))
        for (size_t k = 0; k < np; ++k)
          if (const auto x = pts.at(c.points[k], f)) sum[k] += T->inverse() * *x, ++seen[k];
    for (size_t k = 0; k < np; ++k)
      if (seen[k]) c.shape[k] = sum[k] / seen[k], placed[k] = 1;
  }
  c.pose.assign(frames, std::nullopt);
  int posed = 0;
  for (int f = 0; f < frames; ++f) posed += (c.pose[f] = fit_pose(c, pts, f, min_extent)).has_value();
  return posed > 0;
}

// The point fixed in the cluster's frame about which `ys` (per marker, its positions in that
// frame) turn: algebraic sphere fit with one radius per marker (the radii eliminated), then
// Gauss–Newton on the distances. A ridge towards the markers' centroid holds the directions
// the motion leaves undetermined.
struct SphereFit {
  Eigen::Vector3d centre;
  Eigen::Matrix3d info;  // Σ (u − ū)(u − ū)ᵀ over observations: the directions' scatter
  double rms = 0;
  int count = 0;
};

SphereFit fit_sphere(const std::vector<std::vector<Eigen::Vector3d>>& ys) {
  SphereFit out;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& y : ys)
    for (const auto& v : y) centroid += v, ++out.count;
  centroid /= std::max(1, out.count);
  // |y|² = 2 yᵀc + d_i per marker; subtracting each marker's means removes d_i. Centred on
  // the centroid for conditioning.
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& y : ys) {
    if (y.empty()) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double mean_sq = 0;
    for (const auto& v : y) mean += v - centroid, mean_sq += (v - centroid).squaredNorm();
    mean /= double(y.size());
    mean_sq /= double(y.size());
    for (const auto& v : y) {
      const Eigen::Vector3d d = (v - centroid) - mean;
      S += 4 * d * d.transpose();
      b += 2 * d * ((v - centroid).squaredNorm() - mean_sq);
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  const double ridge = 1e-3 * std::max(es.eigenvalues().maxCoeff(), 1e-300);
  Eigen::Vector3d c = (S + ridge * Eigen::Matrix3d::Identity()).ldlt().solve(b);  // relative to the centroid

  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    double sq = 0;
    for (const auto& y : ys) {
      if (y.empty()) continue;
      double r = 0;
      Eigen::Vector3d ubar = Eigen::Vector3d::Zero();
      for (const auto& v : y) {
        const Eigen::Vector3d d = v - centroid - c;
        const double n = std::max(d.norm(), 1e-12);
        r += n, ubar += d / n;
      }
      r /= double(y.size());
      ubar /= double(y.size());
      for (const auto& v : y) {
        const Eigen::Vector3d d = v - centroid - c;
        const double n = std::max(d.norm(), 1e-12);
        const Eigen::Vector3d u = d / n - ubar;  // −∂e/∂c, the radius eliminated
        H += u * u.transpose();
        g += u * (n - r);
        sq += (n - r) * (n - r);
      }
    }
    out.info = H;
    out.rms = std::sqrt(sq / std::max(1, out.count));
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eh(H);
    const Eigen::Vector3d step =
        (H + 1e-3 * std::max(eh.eigenvalues().maxCoeff(), 1e-300) * Eigen::Matrix3d::Identity()).ldlt().solve(g);
    c += step;
    if (step.norm() < 1e-9 * (1 + c.norm())) break;
  }
  out.centre = centroid + c;
  return out;
}

}  // namespace

Eigen::Matrix3d JointCentre::information_at(int frame) const {
  Eigen::Quaterniond q;
  q.coeffs() = rotations.row(frame).transpose();
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return R * information * R.transpose();
}

std::vector<JointCentre> functional_joint_centres(const Skeleton& sk, const MarkerSet& set,
                                                  const std::vector<int>& columns, const MarkerTrajectories& m,
                                                  const JointCentreOptions& o) {
  const int nf = m.frame_count(), nj = sk.size();
  std::vector<JointCentre> centres;
  if (nf == 0) return centres;
  const int first = std::clamp(o.first_frame, 0, nf - 1);
  const int last = o.last_frame < 0 ? nf - 1 : std::clamp(o.last_frame, first, nf - 1);
  const std::vector<int> sample = spaced_frames(first, last, std::max(1, o.max_frames));

  std::vector<std::vector<PointRef>> points(nj);
  for (size_t i = 0; i < set.markers.size(); ++i)
    if (columns[i] >= 0 && set.markers[i].weight > 0 && set.markers[i].joint >= 0)
      points[set.markers[i].joint].push_back({columns[i], -1});
  std::vector<char> marked(nj);
  for (int j = 0; j < nj; ++j) marked[j] = !points[j].empty();

  // A cluster needs a spread of points, relative to the skeleton: 1% of its largest bone.
  double longest = 0;
  for (int j = 0; j < nj; ++j) longest = std::max(longest, double(sk.rest[j].translation.norm()));
  const double min_extent = 0.01 * longest;

  const Points pts(m, centres);
  std::vector<std::optional<Cluster>> clusters(nj);
  for (int j = 0; j < nj; ++j) {  // parents before children
    if (!marked[j]) continue;
    // The nearest marked ancestor whose cluster stands; for a segment with none, a sibling
    // starting at the same point (segments that branch from an unmarked joint, such as a pelvis
    // split into hip and back links): the point they share is the joint of both.
    int a = sk.parents[j];
    while (a >= 0 && !(marked[a] && clusters[a])) a = sk.parents[a];
    if (a < 0 && sk.parents[j] >= 0 && sk.rest[j].translation.norm() == 0)
      for (int b = 0; b < j && a < 0; ++b)
        if (sk.parents[b] == sk.parents[j] && clusters[b] && sk.rest[b].translation.norm() == 0) a = b;
    if (a >= 0) {
      const Cluster& ca = *clusters[a];
      std::vector<std::vector<Eigen::Vector3d>> ys(points[j].size());
      for (int f : sample) {
        if (!ca.pose[f]) continue;
        const Eigen::Isometry3d inv = ca.pose[f]->inverse();
        for (size_t k = 0; k < points[j].size(); ++k)
          if (const auto x = pts.at(points[j][k], f)) ys[k].push_back(inv * *x);
      }
      const SphereFit fit = fit_sphere(ys);
      if (fit.count >= 10) {
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(fit.info / fit.count);
        const Eigen::Vector3d lambda = es.eigenvalues().cwiseMax(0.0);
        const double spread = lambda.maxCoeff();
        // Farther from its markers than the skeleton's longest bone is no joint of theirs.
        bool near = false;
        for (const auto& y : ys)
          for (const auto& v : y) near |= (v - fit.centre).norm() < 1.5 * longest;
        if (spread >= o.min_spread && (o.max_rms <= 0 || fit.rms <= o.max_rms) && near && fit.centre.allFinite()) {
          JointCentre c;
          c.joint = j;
          c.cluster = a;
          c.rms = fit.rms;
          c.spread = spread;
          c.frames = static_cast<int>(ys.empty() ? 0 : ys[0].size());
          for (const auto& y : ys) c.frames = std::max(c.frames, static_cast<int>(y.size()));
          c.information = fit.info / std::max(fit.rms * fit.rms, 1e-12 * longest * longest);
          c.positions.setConstant(nf, 3, kNaN);
          c.rotations.setConstant(nf, 4, kNaN);
          for (int f = 0; f < nf; ++f)
            if (ca.pose[f]) {
              c.positions.row(f) = (*ca.pose[f] * fit.centre).transpose();
              c.rotations.row(f) = Eigen::Quaterniond(ca.pose[f]->linear()).coeffs().transpose();
            }
          centres.push_back(std::move(c));
          points[j].push_back({-1, static_cast<int>(centres.size()) - 1});
        }
      }
    }
    Cluster c;
    c.points = points[j];
    if (build_cluster(c, pts, nf, sample, min_extent)) clusters[j] = std::move(c);
  }
  return centres;
}

std::vector<int> diverse_frames(const MarkerTrajectories& m, const std::vector<int>& columns, int first, int last,
                                int count) {
  const int nf = m.frame_count();
  if (nf == 0 || count <= 0) return {};
  first = std::clamp(first, 0, nf - 1);
  last = last < 0 ? nf - 1 : std::clamp(last, first, nf - 1);
  std::vector<int> used;
  for (int c : columns)
    if (c >= 0) used.push_back(c);
  const std::vector<int> candidates = spaced_frames(first, last, 3000);
  if (static_cast<int>(candidates.size()) <= count) return candidates;
  // Translation-free distance between two frames over the markers both see.
  auto distance = [&](int a, int b) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double sq = 0;
    int n = 0;
    for (int c : used)
      if (m.valid(a, c) && m.valid(b, c)) {
        const Eigen::Vector3d d = m.at(a, c) - m.at(b, c);
        mean += d, sq += d.squaredNorm(), ++n;
      }
    if (n < 3) return 0.0;  // too little in common to tell
    mean /= n;
    return sq / n - mean.squaredNorm();
  };
  // Start from the frame that sees the most markers.
  size_t start = 0;
  int most = -1;
  for (size_t k = 0; k < candidates.size(); ++k) {
    int n = 0;
    for (int c : used) n += m.valid(candidates[k], c);
    if (n > most) most = n, start = k;
  }
  std::vector<double> nearest(candidates.size(), std::numeric_limits<double>::infinity());
  std::vector<int> chosen{candidates[start]};
  size_t pick = start;
  while (static_cast<int>(chosen.size()) < count) {
    size_t next = pick;
    double far = -1;
    for (size_t k = 0; k < candidates.size(); ++k) {
      nearest[k] = std::min(nearest[k], distance(candidates[k], candidates[pick]));
      if (nearest[k] > far) far = nearest[k], next = k;
    }
    if (far <= 0) break;  // every frame is one already chosen
    pick = next;
    chosen.push_back(candidates[pick]);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace animkit::mocap
