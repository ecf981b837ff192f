#include "animkit/skeleton/coordinate_model.h"

#include <algorithm>
#include <cmath>

namespace animkit {
namespace {

// The knot interval holding q (q inside [x_0, x_n−1]).
size_t interval(const std::vector<double>& x, double q) {
  const size_t k = static_cast<size_t>(std::upper_bound(x.begin(), x.end(), q) - x.begin());
  return std::min(k == 0 ? 0 : k - 1, x.size() - 2);
}

CoordinateFunction cubic(const std::vector<double>& x, const std::vector<double>& y) {
  CoordinateFunction f;
  f.kind = CoordinateFunction::Kind::Cubic;
  f.x = x;
  f.a = y;
  f.b.assign(x.size(), 0.0);
  f.c.assign(x.size(), 0.0);
  f.d.assign(x.size(), 0.0);
  return f;
}

}  // namespace

double CoordinateFunction::value(double q) const {
  double v = 0;
  switch (kind) {
    case Kind::Linear: v = slope * q + intercept; break;
    case Kind::Polynomial:
      for (double k : coefficients) v = v * q + k;
      break;
    case Kind::Cubic: {
      if (q < x.front()) {
        v = a.front() + (q - x.front()) * b.front();
      } else if (q > x.back()) {
        v = a.back() + (q - x.back()) * b.back();
      } else {
        const size_t k = interval(x, q);
        const double h = q - x[k];
        v = a[k] + h * (b[k] + h * (c[k] + h * d[k]));
      }
      break;
    }
  }
  return scale * v;
}

double CoordinateFunction::derivative(double q) const {
  double v = 0;
  switch (kind) {
    case Kind::Linear: v = slope; break;
    case Kind::Polynomial: {
      double p = 0;
      for (double k : coefficients) v = v * q + p, p = p * q + k;
      break;
    }
    case Kind::Cubic:
      if (q < x.front()) {
        v = b.front();
      } else if (q > x.back()) {
        v = b.back();
      } else {
        const size_t k = interval(x, q);
        const double h = q - x[k];
        v = b[k] + h * (2 * c[k] + 3 * h * d[k]);
      }
      break;
  }
  return scale * v;
}

CoordinateFunction CoordinateFunction::constant(double v) { return linear(0, v); }

CoordinateFunction CoordinateFunction::linear(double slope, double intercept) {
  CoordinateFunction f;
  f.slope = slope;
  f.intercept = intercept;
  return f;
}

CoordinateFunction CoordinateFunction::polynomial(std::vector<double> highest_first) {
  CoordinateFunction f;
  f.kind = Kind::Polynomial;
  f.coefficients = std::move(highest_first);
  return f;
}

CoordinateFunction CoordinateFunction::piecewise_linear(const std::vector<double>& x, const std::vector<double>& y) {
  CoordinateFunction f = cubic(x, y);
  const size_t n = x.size();
  for (size_t i = 0; i + 1 < n; ++i) f.b[i] = (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
  f.b[n - 1] = f.b[n - 2];
  return f;
}

CoordinateFunction CoordinateFunction::simm_spline(const std::vector<double>& x, const std::vector<double>& y) {
  CoordinateFunction f = cubic(x, y);
  const size_t n = x.size();
  std::vector<double>&b = f.b, &c = f.c, &d = f.d;
  if (n == 2) {
    b[0] = b[1] = (y[1] - y[0]) / (x[1] - x[0]);
    return f;
  }
  // The tridiagonal system for σ_i (a third of the second derivative's half): diagonal b,
  // off-diagonal d (the intervals), right-hand side c (differences of the divided differences).
  d[0] = x[1] - x[0];
  c[1] = (y[1] - y[0]) / d[0];
  for (size_t i = 1; i + 1 < n; ++i) {
    d[i] = x[i + 1] - x[i];
    b[i] = 2 * (d[i - 1] + d[i]);
    c[i + 1] = (y[i + 1] - y[i]) / d[i];
    c[i] = c[i + 1] - c[i];
  }
  // End conditions: the third derivative at each end matches the cubic through the four end
  // points (divided differences); with three points, none (σ = 0 at the ends' equations).
  b[0] = -d[0];
  b[n - 1] = -d[n - 2];
  c[0] = c[n - 1] = 0;
  if (n > 3) {
    c[0] = c[2] / (x[3] - x[1]) - c[1] / (x[2] - x[0]);
    c[n - 1] = c[n - 2] / (x[n - 1] - x[n - 3]) - c[n - 3] / (x[n - 2] - x[n - 4]);
    c[0] = c[0] * d[0] * d[0] / (x[3] - x[0]);
    c[n - 1] = -c[n - 1] * d[n - 2] * d[n - 2] / (x[n - 1] - x[n - 4]);
  }
  for (size_t i = 1; i < n; ++i) {  // elimination
    const double t = d[i - 1] / b[i - 1];
    b[i] -= t * d[i - 1];
    c[i] -= t * c[i - 1];
  }
  c[n - 1] /= b[n - 1];  // back substitution: c holds σ
  for (size_t i = n - 1; i-- > 0;) c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
  // The polynomial's coefficients per interval.
  b[n - 1] = (y[n - 1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2 * c[n - 1]);
  for (size_t i = 0; i + 1 < n; ++i) {
    b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2 * c[i]);
    d[i] = (c[i + 1] - c[i]) / d[i];
    c[i] *= 3;
  }
  c[n - 1] *= 3;
  d[n - 1] = d[n - 2];
  return f;
}

CoordinateFunction CoordinateFunction::natural_spline(const std::vector<double>& x, const std::vector<double>& y) {
  CoordinateFunction f = cubic(x, y);
  const size_t n = x.size();
  if (n == 2) return piecewise_linear(x, y);
  // Second derivatives M (M_0 = M_n−1 = 0) by the Thomas algorithm on the interior equations.
  std::vector<double> h(n - 1), M(n, 0.0), diag(n, 1.0), rhs(n, 0.0), upper(n, 0.0);
  for (size_t i = 0; i + 1 < n; ++i) h[i] = x[i + 1] - x[i];
  for (size_t i = 1; i + 1 < n; ++i) {
    diag[i] = 2 * (h[i - 1] + h[i]);
    upper[i] = h[i];
    rhs[i] = 6 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
  }
  for (size_t i = 2; i + 1 < n; ++i) {
    const double t = h[i - 1] / diag[i - 1];
    diag[i] -= t * upper[i - 1];
    rhs[i] -= t * rhs[i - 1];
  }
  for (size_t i = n - 2; i >= 1; --i) M[i] = (rhs[i] - upper[i] * M[i + 1]) / diag[i];
  for (size_t i = 0; i + 1 < n; ++i) {
    f.b[i] = (y[i + 1] - y[i]) / h[i] - h[i] * (2 * M[i] + M[i + 1]) / 6;
    f.c[i] = M[i] / 2;
    f.d[i] = (M[i + 1] - M[i]) / (6 * h[i]);
  }
  const size_t k = n - 2;
  f.b[n - 1] = f.b[k] + h[k] * (2 * f.c[k] + 3 * h[k] * f.d[k]);
  return f;
}

int CoordinateModel::find(const std::string& name) const {
  for (size_t i = 0; i < coordinates.size(); ++i)
    if (coordinates[i].name == name) return static_cast<int>(i);
  return -1;
}

Eigen::VectorXd CoordinateModel::defaults() const {
  Eigen::VectorXd q(coordinates.size());
  for (size_t i = 0; i < coordinates.size(); ++i) q[i] = coordinates[i].default_value;
  complete(q);
  return q;
}

void CoordinateModel::complete(Eigen::VectorXd& q) const {
  for (size_t i = 0; i < coordinates.size(); ++i)
    if (coordinates[i].locked) q[i] = coordinates[i].default_value;
  for (int i : coupling_order) q[i] = coordinates[i].coupling.value(q[coordinates[i].independent]);
}

Eigen::Isometry3d coordinate_joint_motion(const CoordinateJoint& joint, const Eigen::VectorXd& q) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const CoordinateAxis& a : joint.axes) {
    const double v = a.function.value(a.coordinate >= 0 ? q[a.coordinate] : 0.0);
    if (a.rotation)
      R = R * Eigen::AngleAxisd(v, a.axis).toRotationMatrix();
    else
      t += v * a.axis;
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = t;
  return X;
}

void CoordinateModel::local_transforms(const Eigen::VectorXd& q0, std::vector<Eigen::Isometry3d>& out) const {
  Eigen::VectorXd q = q0;
  complete(q);
  out.resize(joints.size());
  for (size_t j = 0; j < joints.size(); ++j)
    out[j] = joints[j].before * coordinate_joint_motion(joints[j], q) * joints[j].after;
}

}  // namespace animkit
