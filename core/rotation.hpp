// 3×3 rotation matrices for the arm and hand models (row-major, acting on column vectors: v_lab = R · v_local).
#pragma once

#include <array>
#include <cmath>

#include "core/geometry.hpp"

namespace graspd::core {

struct Mat3 {
  std::array<std::array<double, 3>, 3> m{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};

  constexpr Vec3 col(int c) const { return {m[0][c], m[1][c], m[2][c]}; }
  constexpr Vec3 operator*(const Vec3& v) const {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
  }
  constexpr Mat3 operator*(const Mat3& o) const {
    Mat3 r;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) r.m[i][j] = m[i][0] * o.m[0][j] + m[i][1] * o.m[1][j] + m[i][2] * o.m[2][j];
    }
    return r;
  }
  constexpr Mat3 transposed() const {
    Mat3 r;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) r.m[i][j] = m[j][i];
    }
    return r;
  }
};

// Right-handed rotations by `rad` about the X, Y and Z axes.
inline Mat3 rot_x(double rad) {
  const double c = std::cos(rad), s = std::sin(rad);
  return Mat3{{{{1, 0, 0}, {0, c, -s}, {0, s, c}}}};
}
inline Mat3 rot_y(double rad) {
  const double c = std::cos(rad), s = std::sin(rad);
  return Mat3{{{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}}};
}
inline Mat3 rot_z(double rad) {
  const double c = std::cos(rad), s = std::sin(rad);
  return Mat3{{{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}}};
}

inline constexpr double kPi = 3.14159265358979323846;
constexpr double deg_to_rad(double deg) { return deg * (kPi / 180.0); }
constexpr double rad_to_deg(double rad) { return rad * (180.0 / kPi); }

}  // namespace graspd::core
