// Implicit (backward-Euler) squeeze damping for an inertial integrator.
//
// The squeeze part of the pair lubrication, F_i = -c (n . (v_i - v_j) - u) n with
// c = eta_f R_sq (and -F_i on j), damps the pair's normal relative velocity at the rate
// c (1/m_i + 1/m_j). At the regularised gap h_min this is by far the stiffest rate of
// the inertial model (St = 0.01: about 60 times the sliding rate), and an explicit step
// must stay below a few times m / c. Taken implicitly over a kick of length tau,
//
//     (M + tau D) v' = M v + tau D u,   D = sum_k c_k b_k b_k^T,  b_k = n_k (e_i - e_j),
//
// the kick is unconditionally stable and dissipative, conserves momentum (every term is
// pairwise; to the solver's residual), and has the right limit where tau c_k >> m: the pair's
// relative velocity relaxes to the value at which the squeeze balances the other forces, the
// overdamped answer. (An exact exponential or Shardlow-type pair update followed by an explicit
// drift would overshoot the approach of such pairs by tau c / m.)
//
// The system is symmetric positive definite; it is solved by conjugate gradients with
// the 3x3 block-Jacobi preconditioner m_i I + tau sum_k c_k n_k n_k^T, starting from v.
// A term with j < 0 has a partner of prescribed velocity (a wall particle); u is then
// the normal component of that velocity, and for a sphere pair the normal component of
// the velocity offset of j's periodic image (Lees-Edwards), so that the approach rate
// is n . (v_i - v_j) - u in both cases.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "conjugate_gradients.hpp"
#include "vec3.hpp"

namespace confsusp {

// One pair's squeeze: F_i = -c (n . (v_i - v_j) - u) n, F_j = -F_i (j < 0: no v_j, no F_j).
struct SqueezeTerm {
    int32_t i = 0, j = -1;
    Vec3 n;
    double c = 0.0; // eta_f R_sq [force / velocity]
    double u = 0.0; // normal velocity of the partner's frame
};

using SqueezeSolveResult = ConjugateGradientResult;

// y_p = B_p x_p for every sphere p, B_p a symmetric 3x3 block stored as xx, xy, xz, yy, yz, zz.
inline void apply_symmetric_blocks(const double* blocks, const double* x, double* y,
                                   std::size_t n) {
    for (std::size_t p = 0; p < n; ++p) {
        const double* b = &blocks[6 * p];
        const double xx = x[3 * p], xy = x[3 * p + 1], xz = x[3 * p + 2];
        y[3 * p] = b[0] * xx + b[1] * xy + b[2] * xz;
        y[3 * p + 1] = b[1] * xx + b[3] * xy + b[4] * xz;
        y[3 * p + 2] = b[2] * xx + b[4] * xy + b[5] * xz;
    }
}

// Approach rate n . (v_i - v_j) - u of a term at velocities vel (3N).
inline double squeeze_rate(const SqueezeTerm& t, const double* vel) {
    Vec3 dv = load(vel, static_cast<std::size_t>(t.i));
    if (t.j >= 0)
        dv = dv - load(vel, static_cast<std::size_t>(t.j));
    return dot(t.n, dv) - t.u;
}

// Replaces vel (3N) by the solution v' of (M + tau D) v' = M v + tau D u.
// inv_mass: 1/m per sphere. rtol: residual of the momentum balance to reach, relative to
// tau times the squeeze forces at v; max_iter: at most this many iterations (converged =
// false beyond). correction (3N, or null): in, a first guess of v' - v (the previous
// kick's: consecutive kicks need nearly the same); out, v' - v.
inline SqueezeSolveResult solve_implicit_squeeze(const std::vector<SqueezeTerm>& terms,
                                                 const double* inv_mass, std::size_t n, double tau,
                                                 double* vel, double rtol = 1e-9,
                                                 int max_iter = 1000,
                                                 double* correction = nullptr) {
    SqueezeSolveResult out;
    const std::size_t dim = 3 * n;
    if (terms.empty() || n == 0) {
        if (correction)
            std::fill(correction, correction + dim, 0.0);
        return out;
    }
    // The operator A = M + tau D is stored in the form its products need. A term with a
    // prescribed partner (j < 0) adds tau c n n^T to its sphere's diagonal 3x3 block, which
    // also holds the mass; a sphere pair is kept as its scaled normal b = sqrt(tau c) n, whose
    // part of A x is b (b . (x_i - x_j)) on i and the opposite on j (less work per iteration).
    struct ScaledPair {
        int32_t i, j;
        Vec3 b;
    };
    std::vector<ScaledPair> pairs;
    pairs.reserve(terms.size());
    std::vector<double> tc(terms.size());
    std::vector<double> diag(6 * n, 0.0), pre(6 * n); // symmetric blocks: xx, xy, xz, yy, yz, zz
    for (std::size_t p = 0; p < n; ++p)
        diag[6 * p] = diag[6 * p + 3] = diag[6 * p + 5] = 1.0 / inv_mass[p];
    auto add_block = [](double* b, const Vec3& e, double w) {
        b[0] += w * e.x * e.x, b[1] += w * e.x * e.y, b[2] += w * e.x * e.z;
        b[3] += w * e.y * e.y, b[4] += w * e.y * e.z, b[5] += w * e.z * e.z;
    };
    for (std::size_t k = 0; k < terms.size(); ++k) {
        const SqueezeTerm& t = terms[k];
        tc[k] = tau * t.c;
        if (t.j < 0)
            add_block(&diag[6 * static_cast<std::size_t>(t.i)], t.n, tc[k]);
        else
            pairs.push_back({t.i, t.j, std::sqrt(tc[k]) * t.n});
    }
    // block-Jacobi preconditioner: the inverse of each sphere's whole diagonal block
    std::copy(diag.begin(), diag.end(), pre.begin());
    for (const ScaledPair& q : pairs) {
        add_block(&pre[6 * static_cast<std::size_t>(q.i)], q.b, 1.0);
        add_block(&pre[6 * static_cast<std::size_t>(q.j)], q.b, 1.0);
    }
    for (std::size_t p = 0; p < n; ++p) { // the inverse by cofactors (the blocks are SPD)
        double* b = &pre[6 * p];
        const double xx = b[0], xy = b[1], xz = b[2], yy = b[3], yz = b[4], zz = b[5];
        const double c_xx = yy * zz - yz * yz, c_xy = xz * yz - xy * zz, c_xz = xy * yz - xz * yy;
        const double s = 1.0 / (xx * c_xx + xy * c_xy + xz * c_xz);
        b[0] = s * c_xx, b[1] = s * c_xy, b[2] = s * c_xz;
        b[3] = s * (xx * zz - xz * xz), b[4] = s * (xy * xz - xx * yz),
        b[5] = s * (xx * yy - xy * xy);
    }
    // y = A x (the u terms are constant: they enter the right-hand side)
    auto apply = [&](const double* x, double* y) {
        apply_symmetric_blocks(diag.data(), x, y, n);
        for (const ScaledPair& q : pairs) {
            const std::size_t i = 3 * static_cast<std::size_t>(q.i);
            const std::size_t j = 3 * static_cast<std::size_t>(q.j);
            const double w = q.b.x * (x[i] - x[j]) + q.b.y * (x[i + 1] - x[j + 1]) +
                             q.b.z * (x[i + 2] - x[j + 2]);
            y[i] += w * q.b.x, y[i + 1] += w * q.b.y, y[i + 2] += w * q.b.z;
            y[j] -= w * q.b.x, y[j + 1] -= w * q.b.y, y[j + 2] -= w * q.b.z;
        }
    };
    // z = P^-1 r; returns r . z
    auto precondition = [&](const double* r, double* z) {
        apply_symmetric_blocks(pre.data(), r, z, n);
        return sum_of_products(r, z, dim);
    };
    // the correction x = v' - v solves A x = r_0 = tau (squeeze forces at v)
    std::vector<double> x(dim, 0.0), r(dim, 0.0);
    for (std::size_t k = 0; k < terms.size(); ++k) {
        const SqueezeTerm& t = terms[k];
        const Vec3 f = (-tc[k] * squeeze_rate(t, vel)) * t.n;
        add_to(r.data(), static_cast<std::size_t>(t.i), f);
        if (t.j >= 0)
            add_to(r.data(), static_cast<std::size_t>(t.j), -f);
    }
    out = conjugate_gradients(apply, precondition, x, r, correction, rtol, max_iter);
    for (std::size_t k = 0; k < dim; ++k)
        vel[k] += x[k];
    if (correction)
        std::copy(x.begin(), x.end(), correction);
    return out;
}

} // namespace confsusp
