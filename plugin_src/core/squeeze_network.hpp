// The squeeze network as a preconditioner of a sphere-suspension resistance problem.
//
// Both of the project's implicit solves, the inertial kick (M + tau R) U' = ... of
// implicit_lubrication.hpp and the overdamped step (R + drag) U = F, are symmetric
// positive definite systems in U = (v_i, w_i) per sphere whose stiff part is the pair
// squeeze, c (n . (v_i - v_j)) with c ~ 1/h. Block Jacobi (the sphere's own 6x6 block)
// leaves the chains of near contacts that the squeeze couples to the outer iterations,
// which then need 50-150 of them. This preconditioner keeps the diagonal 6x6 blocks D_p
// and adds the squeeze couplings between spheres, -c n n^T between the translations of i
// and j:
//
//     P = blockdiag(D_p) + sum_pairs (-c n n^T in blocks ij and ji).
//
// P is positive definite when the operator is: a pair's axial (squeeze) modes decouple
// from its other modes, so P is the operator with the pairs' non-squeeze couplings between
// spheres dropped, each of which is a positive semi-definite pair term restricted to its
// diagonal. P z = r is solved with the rotations eliminated sphere by sphere (they couple
// only within a diagonal block): (S + O) z_v = r_v - G r_w on the translations, with
// S = D_vv - G D_wv, G = D_vw D_ww^-1 and O the couplings, by CG with the 3x3 blocks S as
// its preconditioner to inner_rtol; then z_w = D_ww^-1 r_w - G^T z_v. The inner solve is
// inexact on purpose, so the outer CG must be the flexible one (conjugate_gradients.hpp).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "conjugate_gradients.hpp"
#include "vec3.hpp"

namespace confsusp {

// One squeeze coupling between spheres i and j: b = sqrt(c) n, the coupling -b b^T.
struct SqueezeCoupling {
    int32_t i, j;
    Vec3 b;
};

namespace squeeze_network_detail {

// In-place inverse of a 3x3 matrix (row-major) by cofactors; false if it is singular.
inline bool invert3(double* a) {
    const double c00 = a[4] * a[8] - a[5] * a[7], c01 = a[5] * a[6] - a[3] * a[8],
                 c02 = a[3] * a[7] - a[4] * a[6];
    const double det = a[0] * c00 + a[1] * c01 + a[2] * c02;
    if (!(std::fabs(det) > 0.0) || !std::isfinite(det))
        return false;
    const double s = 1.0 / det;
    const double b[9] = {s * c00, s * (a[2] * a[7] - a[1] * a[8]), s * (a[1] * a[5] - a[2] * a[4]),
                         s * c01, s * (a[0] * a[8] - a[2] * a[6]), s * (a[2] * a[3] - a[0] * a[5]),
                         s * c02, s * (a[1] * a[6] - a[0] * a[7]), s * (a[0] * a[4] - a[1] * a[3])};
    for (int k = 0; k < 9; ++k)
        a[k] = b[k];
    return true;
}

// y = B x for a 3x3 block (row-major), x and y 3-vectors; transposed: y = B^T x
inline void apply3(const double* B, const double* x, double* y) {
    for (int r = 0; r < 3; ++r)
        y[r] = B[3 * r] * x[0] + B[3 * r + 1] * x[1] + B[3 * r + 2] * x[2];
}
inline void apply3_transposed(const double* B, const double* x, double* y) {
    for (int c = 0; c < 3; ++c)
        y[c] = B[c] * x[0] + B[3 + c] * x[1] + B[6 + c] * x[2];
}

} // namespace squeeze_network_detail

class SqueezeNetworkPreconditioner {
  public:
    // Scratch of one solve (the inner CG's vectors), kept by the caller so that apply
    // stays a const function of its arguments.
    struct Scratch {
        std::vector<double> x, r;
    };

    // Relative residual and iteration cap of the inner solve.
    double inner_rtol = 0.1;
    int inner_max_iter = 200;

    // diag: the operator's diagonal 6x6 blocks (36 n, row-major, rows and columns v then
    // w); couplings: the squeeze couplings between spheres (both indices in [0, n)). False
    // if a block's rotational part or its Schur complement is singular.
    bool prepare(const double* diag, std::size_t n, std::vector<SqueezeCoupling> couplings) {
        using namespace squeeze_network_detail;
        n_ = n;
        couplings_ = std::move(couplings);
        blocks_.assign(36 * n, 0.0);
        bool ok = true;
        for (std::size_t p = 0; p < n; ++p) {
            const double* D = &diag[36 * p];
            double* S = &blocks_[36 * p]; // S (9), S^-1 (9), D_ww^-1 (9), G (9)
            double* S_inv = S + 9;
            double* W_inv = S + 18;
            double* G = S + 27;
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c)
                    W_inv[3 * r + c] = D[6 * (r + 3) + (c + 3)];
            if (!invert3(W_inv)) {
                ok = false;
                continue;
            }
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) {
                    double g = 0.0;
                    for (int k = 0; k < 3; ++k)
                        g += D[6 * r + (k + 3)] * W_inv[3 * k + c];
                    G[3 * r + c] = g;
                }
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) {
                    double v = D[6 * r + c];
                    for (int k = 0; k < 3; ++k)
                        v -= G[3 * r + k] * D[6 * (k + 3) + c];
                    S[3 * r + c] = S_inv[3 * r + c] = v;
                }
            ok = invert3(S_inv) && ok;
        }
        return ok;
    }

    // z = P^-1 r (approximately, to inner_rtol; 6 n entries each); returns r . z.
    double apply(const double* r, double* z, Scratch& s) const {
        using namespace squeeze_network_detail;
        const std::size_t n = n_, dim3 = 3 * n;
        s.x.assign(dim3, 0.0);
        s.r.resize(dim3);
        double t[3];
        for (std::size_t p = 0; p < n; ++p) { // r_v - G r_w
            apply3(&blocks_[36 * p + 27], &r[6 * p + 3], t);
            for (int d = 0; d < 3; ++d)
                s.r[3 * p + d] = r[6 * p + d] - t[d];
        }
        auto translation_apply = [&](const double* xv, double* y) {
            for (std::size_t p = 0; p < n; ++p)
                apply3(&blocks_[36 * p], &xv[3 * p], &y[3 * p]);
            for (const SqueezeCoupling& q : couplings_) {
                const std::size_t i = 3 * static_cast<std::size_t>(q.i);
                const std::size_t j = 3 * static_cast<std::size_t>(q.j);
                const double wi = q.b.x * xv[i] + q.b.y * xv[i + 1] + q.b.z * xv[i + 2];
                const double wj = q.b.x * xv[j] + q.b.y * xv[j + 1] + q.b.z * xv[j + 2];
                y[i] -= wj * q.b.x, y[i + 1] -= wj * q.b.y, y[i + 2] -= wj * q.b.z;
                y[j] -= wi * q.b.x, y[j + 1] -= wi * q.b.y, y[j + 2] -= wi * q.b.z;
            }
        };
        auto translation_precondition = [&](const double* rv, double* zv) {
            for (std::size_t p = 0; p < n; ++p)
                apply3(&blocks_[36 * p + 9], &rv[3 * p], &zv[3 * p]);
            return sum_of_products(rv, zv, dim3);
        };
        conjugate_gradients(translation_apply, translation_precondition, s.x, s.r, nullptr,
                            inner_rtol, inner_max_iter);
        double u[3];
        for (std::size_t p = 0; p < n; ++p) { // z_w = D_ww^-1 r_w - G^T z_v
            apply3(&blocks_[36 * p + 18], &r[6 * p + 3], t);
            apply3_transposed(&blocks_[36 * p + 27], &s.x[3 * p], u);
            for (int d = 0; d < 3; ++d) {
                z[6 * p + d] = s.x[3 * p + d];
                z[6 * p + 3 + d] = t[d] - u[d];
            }
        }
        return sum_of_products(r, z, 6 * n);
    }

  private:
    std::vector<SqueezeCoupling> couplings_;
    std::vector<double> blocks_; // per sphere: S, S^-1, D_ww^-1, G (9 each)
    std::size_t n_ = 0;
};

} // namespace confsusp
