// Preconditioned conjugate gradients for the implicit kicks (implicit_squeeze.hpp,
// implicit_lubrication.hpp): a symmetric positive definite operator and preconditioner
// given as functions, dense vectors, a fixed order of every sum.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace confsusp {

// sum_k a_k b_k over four interleaved partial sums: one running sum waits on each addition
// (its latency), and the conjugate gradients' dot products were most of a kick's time. The
// order is fixed, so the result does not depend on anything but a and b.
inline double sum_of_products(const double* a, const double* b, std::size_t n) {
    double s[4] = {0.0, 0.0, 0.0, 0.0};
    std::size_t k = 0;
    for (; k + 4 <= n; k += 4)
        for (int l = 0; l < 4; ++l)
            s[l] += a[k + l] * b[k + l];
    for (; k < n; ++k)
        s[0] += a[k] * b[k];
    return (s[0] + s[1]) + (s[2] + s[3]);
}

struct ConjugateGradientResult {
    int iterations = 0;
    double residual = 0.0; // final |r| / |b| (0 when b = 0)
    bool converged = true;
};

// Solves A x = b. On entry r holds b and x is zero; guess (or null) is a first x. On exit
// x is the solution (zero when b is zero or not finite) and r its residual b - A x.
// apply(x, y): y = A x; precondition(r, z): z = P^-1 r, returning r . z. Stops at
// |r| <= rtol |b|, or after max_iter iterations (converged = false), or at a non-finite
// residual (converged = false). flexible: the preconditioner may differ from one iteration
// to the next (an inner iterative solve), and beta is then Polak-Ribiere's,
// z . (r - r_old) / (z_old . r_old), which keeps the iteration converging where the
// classical z . r / (z_old . r_old) would stall.
template <class Apply, class Precondition>
ConjugateGradientResult conjugate_gradients(Apply&& apply, Precondition&& precondition,
                                            std::vector<double>& x, std::vector<double>& r,
                                            const double* guess, double rtol, int max_iter,
                                            bool flexible = false) {
    ConjugateGradientResult out;
    const std::size_t dim = r.size();
    const double b_sq = sum_of_products(r.data(), r.data(), dim);
    const double b_norm = std::sqrt(b_sq);
    if (!std::isfinite(b_norm)) { // NaN or inf input: say so instead of "converged"
        out.converged = false;
        out.residual = b_norm;
        return out;
    }
    if (!(b_norm > 0.0))
        return out;
    std::vector<double> z(dim), p(dim), q(dim), r_old(flexible ? dim : 0);
    double rn_sq = b_sq;
    if (guess) { // start from the guess: r = b - A x
        std::copy(guess, guess + dim, x.begin());
        apply(x.data(), q.data());
        for (std::size_t k = 0; k < dim; ++k)
            r[k] -= q[k];
        rn_sq = sum_of_products(r.data(), r.data(), dim);
    }
    const double stop_sq = rtol * rtol * b_sq;
    double rz = precondition(r.data(), z.data());
    p = z;
    while (rn_sq > stop_sq) {
        if (out.iterations == max_iter) {
            out.converged = false;
            break;
        }
        ++out.iterations;
        apply(p.data(), q.data());
        const double alpha = rz / sum_of_products(p.data(), q.data(), dim);
        if (flexible)
            r_old = r;
        for (std::size_t k = 0; k < dim; ++k) {
            x[k] += alpha * p[k];
            r[k] -= alpha * q[k];
        }
        rn_sq = sum_of_products(r.data(), r.data(), dim);
        if (!std::isfinite(rn_sq)) {
            out.converged = false;
            break;
        }
        const double rz_new = precondition(r.data(), z.data());
        const double beta =
            flexible ? (rz_new - sum_of_products(r_old.data(), z.data(), dim)) / rz : rz_new / rz;
        rz = rz_new;
        for (std::size_t k = 0; k < dim; ++k)
            p[k] = z[k] + beta * p[k];
    }
    out.residual = std::sqrt(rn_sq) / b_norm;
    return out;
}

} // namespace confsusp
