// Implicit (backward-Euler) pair lubrication, every mode, for an inertial integrator.
//
// The implicit squeeze (implicit_squeeze.hpp) lifts the stiffest rate of the inertial
// model; the step is then set by the sliding, rolling and coupling resistances at h_min.
// Taking the whole pair lubrication backward-Euler over a kick of length tau,
//
//     (M + tau R) U' = M U + tau b,   i.e.   (M + tau R) (U' - U) = tau F_lub(U),
//
// with U = (v_i, w_i) per sphere, M the masses and moments of inertia, R the lubrication
// resistance matrix (symmetric positive semi-definite: lubrication.hpp) and F_lub(U) the
// lubrication forces and torques at U (b: those at U = 0, the partners' frames), lifts
// that limit too: the kick is unconditionally stable and dissipative and conserves
// momentum between spheres. What is left to set the step is the contact spring.
//
// The system is solved by conjugate gradients, warm-started from a guess of U' - U, with
// one of two preconditioners: the squeeze network (default: the diagonal 6x6 blocks plus
// the stiff squeeze couplings between spheres, solved inexactly by an inner CG; flexible
// CG outside; 7 outer iterations where block Jacobi needs 55 in a dense bulk cell) or the
// 6x6 block Jacobi alone (each sphere's M_i + tau sum R_ii). Its products use the force
// of the model itself (lubrication_force, with the frames' velocities
// removed, which makes it linear in U): no 12x12 blocks are stored per pair. A term whose
// partner has a prescribed velocity (j < 0: a wall particle, not rotating) adds its ii
// block to the sphere's diagonal, which also holds the mass.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "conjugate_gradients.hpp"
#include "lubrication.hpp"
#include "squeeze_network.hpp"
#include "vec3.hpp"

namespace confsusp {

// One lubricated pair: the geometry (n from j to i, levers), the resistances times the
// viscosity, and the partner's frame: for a sphere pair the translational velocity of
// j's periodic image relative to j (Lees-Edwards), for j < 0 the partner's velocity.
struct LubricationTerm {
    int32_t i = 0, j = -1;
    PairGeometry g;
    PairResistance R;
    Vec3 u;
};

using LubricationSolveResult = ConjugateGradientResult;

// The pair's force and torques at sphere velocities (v_i, w_i, v_j, w_j), j's frame
// velocity included or not.
inline PairForceTorque lubrication_term_force(const LubricationTerm& t, const Vec3& v_i,
                                              const Vec3& w_i, const Vec3& v_j, const Vec3& w_j) {
    return lubrication_force(t.g, t.R, 1.0, v_i, v_j, w_i, w_j, false);
}

namespace implicit_lubrication_detail {

// x (6 per sphere) -> (v, w) of sphere p
inline Vec3 lin(const double* x, std::size_t p) {
    return {x[6 * p], x[6 * p + 1], x[6 * p + 2]};
}
inline Vec3 ang(const double* x, std::size_t p) {
    return {x[6 * p + 3], x[6 * p + 4], x[6 * p + 5]};
}
inline void add6(double* y, std::size_t p, const Vec3& f, const Vec3& t, double s) {
    y[6 * p] += s * f.x, y[6 * p + 1] += s * f.y, y[6 * p + 2] += s * f.z;
    y[6 * p + 3] += s * t.x, y[6 * p + 4] += s * t.y, y[6 * p + 5] += s * t.z;
}

// In-place inverse of a symmetric positive definite 6x6 matrix (row-major) by Cholesky;
// false if it is not positive definite.
inline bool invert_spd6(double* a) {
    double L[36] = {};
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c <= r; ++c) {
            double s = a[6 * r + c];
            for (int k = 0; k < c; ++k)
                s -= L[6 * r + k] * L[6 * c + k];
            if (r == c) {
                if (!(s > 0.0))
                    return false;
                L[6 * r + r] = std::sqrt(s);
            } else {
                L[6 * r + c] = s / L[6 * c + c];
            }
        }
    // inverse of L (lower triangular), then A^-1 = L^-T L^-1
    double Li[36] = {};
    for (int c = 0; c < 6; ++c) {
        Li[6 * c + c] = 1.0 / L[6 * c + c];
        for (int r = c + 1; r < 6; ++r) {
            double s = 0.0;
            for (int k = c; k < r; ++k)
                s -= L[6 * r + k] * Li[6 * k + c];
            Li[6 * r + c] = s / L[6 * r + r];
        }
    }
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) {
            double s = 0.0;
            for (int k = std::max(r, c); k < 6; ++k)
                s += Li[6 * k + r] * Li[6 * k + c];
            a[6 * r + c] = s;
        }
    return true;
}

// y_p = B_p x_p for every sphere, B_p a full 6x6 block
inline void apply_blocks6(const double* blocks, const double* x, double* y, std::size_t n) {
    for (std::size_t p = 0; p < n; ++p) {
        const double* b = &blocks[36 * p];
        const double* xp = &x[6 * p];
        for (int r = 0; r < 6; ++r) {
            const double* row = &b[6 * r];
            y[6 * p + r] = row[0] * xp[0] + row[1] * xp[1] + row[2] * xp[2] + row[3] * xp[3] +
                           row[4] * xp[4] + row[5] * xp[5];
        }
    }
}

} // namespace implicit_lubrication_detail

// The operator M + tau R of a set of terms and its preconditioner, built once for the
// kicks that share the positions (velocity Verlet's second half kick of a step and the
// first of the next), and the kick's solve.
class ImplicitLubrication {
  public:
    // Builds the operator for these terms (kept by reference: they must outlive it and
    // stay unchanged). inv_mass, inv_inertia: per sphere (kept by pointer as well). False
    // if a diagonal block is not positive definite (non-finite input).
    bool prepare(const std::vector<LubricationTerm>& terms, const double* inv_mass,
                 const double* inv_inertia, std::size_t n, double tau) {
        using namespace implicit_lubrication_detail;
        terms_ = &terms, n_ = n, tau_ = tau;
        pairs_.clear();
        // the diagonal 6x6 blocks: M_p plus tau R_ii of the terms with a prescribed partner
        diag_.assign(36 * n, 0.0);
        for (std::size_t p = 0; p < n; ++p)
            for (int d = 0; d < 3; ++d) {
                diag_[36 * p + 7 * d] = 1.0 / inv_mass[p];
                diag_[36 * p + 7 * (d + 3)] = 1.0 / inv_inertia[p];
            }
        double block_ii[36], block_jj[36];
        auto add_scaled = [&](double* dst, const double* src) {
            for (int k = 0; k < 36; ++k)
                dst[k] += tau * src[k];
        };
        for (const LubricationTerm& t : terms) {
            if (t.j >= 0) {
                pairs_.push_back(&t);
                continue;
            }
            pair_resistance_blocks(t.g, pair_blocks(t.g, t.R), 1.0, block_ii, nullptr, nullptr,
                                   nullptr);
            add_scaled(&diag_[36 * static_cast<std::size_t>(t.i)], block_ii);
        }
        // each sphere's whole diagonal block (M, the wall terms and its pairs' ii blocks),
        // inverted below for block Jacobi, and the pairs' scaled squeeze normals
        pre_ = diag_;
        std::vector<SqueezeCoupling> couplings;
        couplings.reserve(pairs_.size());
        for (const LubricationTerm* t : pairs_) {
            pair_resistance_blocks(t->g, pair_blocks(t->g, t->R), 1.0, block_ii, nullptr, nullptr,
                                   block_jj);
            add_scaled(&pre_[36 * static_cast<std::size_t>(t->i)], block_ii);
            add_scaled(&pre_[36 * static_cast<std::size_t>(t->j)], block_jj);
            couplings.push_back({t->i, t->j, std::sqrt(tau * t->R.squeeze) * t->g.n});
        }
        // the squeeze network preconditioner (squeeze_network.hpp) from the whole blocks
        ok_ = network_.prepare(pre_.data(), n, std::move(couplings));
        for (std::size_t p = 0; p < n; ++p)
            ok_ = invert_spd6(&pre_[36 * p]) && ok_;
        return ok_;
    }

    // Whether the preconditioner solves the squeeze network (default) or is the diagonal
    // blocks alone (block Jacobi).
    bool squeeze_network = true;

    // Replaces (vel, omg) (3N each) by the solution U' of (M + tau R) U' = M U + tau b.
    // rtol: residual to reach, relative to tau F_lub(U); max_iter: at most this many
    // iterations (converged = false beyond). correction (6N, per sphere v then w, or
    // null): in, a first guess of U' - U; out, U' - U.
    LubricationSolveResult solve(double* vel, double* omg, double rtol, int max_iter,
                                 double* correction) const {
        using namespace implicit_lubrication_detail;
        const std::size_t n = n_, dim = 6 * n;
        const double tau = tau_;
        LubricationSolveResult out;
        if (!ok_) {
            out.converged = false;
            out.residual = std::nan("");
            return out;
        }
        // y = (M + tau R) x: R x is minus the pair forces at velocities x without the frames
        auto apply = [&](const double* x, double* y) {
            apply_blocks6(diag_.data(), x, y, n);
            for (const LubricationTerm* t : pairs_) {
                const std::size_t i = static_cast<std::size_t>(t->i);
                const std::size_t j = static_cast<std::size_t>(t->j);
                const PairForceTorque f =
                    lubrication_term_force(*t, lin(x, i), ang(x, i), lin(x, j), ang(x, j));
                add6(y, i, f.force_i, f.torque_i, -tau);
                add6(y, j, -1.0 * f.force_i, f.torque_j, -tau);
            }
        };
        auto block_jacobi = [&](const double* r, double* z) {
            apply_blocks6(pre_.data(), r, z, n);
            return sum_of_products(r, z, dim);
        };
        // The squeeze network (squeeze_network.hpp): the squeeze is the stiff part (tau c /
        // m ~ 100 at h_min, St = 0.01) and block Jacobi leaves its chains of near contacts to
        // the outer iterations; with it solved, the outer CG needs about 7 iterations
        // instead of 55 (flexible: the inexact inner solve makes P vary between iterations).
        SqueezeNetworkPreconditioner::Scratch scratch;
        auto solve_squeeze_network = [&](const double* r, double* z) {
            return network_.apply(r, z, scratch);
        };
        // r_0 = tau F_lub(U), with the frames
        std::vector<double> x(dim, 0.0), r(dim, 0.0);
        for (const LubricationTerm& t : *terms_) {
            const std::size_t i = static_cast<std::size_t>(t.i);
            const Vec3 v_i = load(vel, i), w_i = load(omg, i);
            if (t.j >= 0) {
                const std::size_t j = static_cast<std::size_t>(t.j);
                const PairForceTorque f =
                    lubrication_term_force(t, v_i, w_i, load(vel, j) + t.u, load(omg, j));
                add6(r.data(), i, f.force_i, f.torque_i, tau);
                add6(r.data(), j, -1.0 * f.force_i, f.torque_j, tau);
            } else {
                const PairForceTorque f = lubrication_term_force(t, v_i, w_i, t.u, Vec3{});
                add6(r.data(), i, f.force_i, f.torque_i, tau);
            }
        }
        if (squeeze_network)
            out = conjugate_gradients(apply, solve_squeeze_network, x, r, correction, rtol,
                                      max_iter, true);
        else
            out = conjugate_gradients(apply, block_jacobi, x, r, correction, rtol, max_iter);
        for (std::size_t s = 0; s < n; ++s)
            for (int d = 0; d < 3; ++d) {
                vel[3 * s + d] += x[6 * s + d];
                omg[3 * s + d] += x[6 * s + 3 + d];
            }
        if (correction)
            std::copy(x.begin(), x.end(), correction);
        return out;
    }

  private:
    SqueezeNetworkPreconditioner network_;
    const std::vector<LubricationTerm>* terms_ = nullptr;
    std::vector<const LubricationTerm*> pairs_;
    std::vector<double> diag_, pre_;
    std::size_t n_ = 0;
    double tau_ = 0.0;
    bool ok_ = false;
};

// One kick: prepare and solve (see ImplicitLubrication).
inline LubricationSolveResult
solve_implicit_lubrication(const std::vector<LubricationTerm>& terms, const double* inv_mass,
                           const double* inv_inertia, std::size_t n, double tau, double* vel,
                           double* omg, double rtol = 1e-6, int max_iter = 1000,
                           double* correction = nullptr, bool squeeze_network = true) {
    ImplicitLubrication op;
    op.squeeze_network = squeeze_network;
    op.prepare(terms, inv_mass, inv_inertia, n, tau);
    return op.solve(vel, omg, rtol, max_iter, correction);
}

} // namespace confsusp
