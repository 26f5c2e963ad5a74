// Small fixed-size vector algebra used by the physics core.
// Header-only, no dependencies, so that HOOMD-blue and the embedded engine can share it.
#pragma once

#include <cmath>
#include <cstddef>

namespace confsusp {

struct Vec3 {
    double x = 0.0, y = 0.0, z = 0.0;
};

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
inline Vec3 operator*(double s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline Vec3 operator*(const Vec3& a, double s) { return {s * a.x, s * a.y, s * a.z}; }
inline Vec3& operator+=(Vec3& a, const Vec3& b) {
    a.x += b.x;
    a.y += b.y;
    a.z += b.z;
    return a;
}
inline Vec3& operator-=(Vec3& a, const Vec3& b) {
    a.x -= b.x;
    a.y -= b.y;
    a.z -= b.z;
    return a;
}
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

// Vector k of a flat array of 3-vectors (x0 y0 z0 x1 ...), and adding to it.
inline Vec3 load(const double* a, std::size_t k) { return {a[3 * k], a[3 * k + 1], a[3 * k + 2]}; }
inline void add_to(double* a, std::size_t k, const Vec3& v) {
    a[3 * k] += v.x;
    a[3 * k + 1] += v.y;
    a[3 * k + 2] += v.z;
}

// Component of v perpendicular to the unit vector n: (I - n n) . v
inline Vec3 tangential(const Vec3& v, const Vec3& n) { return v - dot(v, n) * n; }

// Symmetric-free 3x3 tensor, row-major; used for virials.
struct Tensor3 {
    double m[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
};

// t += a (x) b, i.e. t_ab += a_a b_b
inline void add_outer(Tensor3& t, const Vec3& a, const Vec3& b) {
    const double av[3] = {a.x, a.y, a.z};
    const double bv[3] = {b.x, b.y, b.z};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            t.m[3 * r + c] += av[r] * bv[c];
}

} // namespace confsusp
