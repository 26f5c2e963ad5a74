// Sparse linear algebra of the overdamped solve's conjugate gradients, on threads: the
// product of a CSR matrix with a vector, the 6x6 block-Jacobi preconditioner (the
// inverses of the diagonal blocks and their product with a vector), and the whole CG
// preconditioned by the squeeze network (core/squeeze_network.hpp). Every output entry
// of the products is computed by one thread with the operations in a fixed order, so the
// results do not depend on the number of threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/conjugate_gradients.hpp"
#include "core/parallel.hpp"
#include "core/squeeze_network.hpp"

namespace confsusp {

// Scalar rows per block of the parallel loops.
constexpr std::size_t kMatvecGrain = 2048;

// y = A x, A in CSR form with n_rows rows and as many columns: each row's products summed
// from zero in storage order (the order of scipy's csr_matvec, so the same numbers).
// False if a column index is out of range (y is then not all written).
inline bool csr_matvec(std::size_t n_rows, const int32_t* indptr, const int32_t* indices,
                       const double* data, const double* x, double* y, int threads = 1) {
    std::atomic<bool> ok{true};
    parallel_for(n_rows, threads, kMatvecGrain, [&](std::size_t begin, std::size_t end) {
        bool in_range = true;
        for (std::size_t r = begin; r < end; ++r) {
            double sum = 0.0;
            for (int32_t q = indptr[r]; q < indptr[r + 1]; ++q) {
                const std::size_t col = static_cast<std::size_t>(static_cast<uint32_t>(indices[q]));
                if (col >= n_rows) {
                    in_range = false;
                    break;
                }
                sum += data[q] * x[col];
            }
            y[r] = sum;
        }
        if (!in_range)
            ok.store(false);
    });
    return ok.load();
}

// Inverts the 6x6 matrix a (row-major, overwritten) into inv by Gauss-Jordan elimination
// with partial pivoting; false if a pivot is exactly zero (the block is singular).
inline bool invert6(double* a, double* inv) {
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c)
            inv[6 * r + c] = r == c ? 1.0 : 0.0;
    for (int c = 0; c < 6; ++c) {
        int pivot = c;
        for (int r = c + 1; r < 6; ++r)
            if (std::fabs(a[6 * r + c]) > std::fabs(a[6 * pivot + c]))
                pivot = r;
        if (!(a[6 * pivot + c] != 0.0))
            return false;
        if (pivot != c)
            for (int e = 0; e < 6; ++e) {
                std::swap(a[6 * c + e], a[6 * pivot + e]);
                std::swap(inv[6 * c + e], inv[6 * pivot + e]);
            }
        const double scale = 1.0 / a[6 * c + c];
        for (int e = 0; e < 6; ++e) {
            a[6 * c + e] *= scale;
            inv[6 * c + e] *= scale;
        }
        for (int r = 0; r < 6; ++r) {
            if (r == c)
                continue;
            const double f = a[6 * r + c];
            if (f == 0.0)
                continue;
            for (int e = 0; e < 6; ++e) {
                a[6 * r + e] -= f * a[6 * c + e];
                inv[6 * r + e] -= f * inv[6 * c + e];
            }
        }
    }
    return true;
}

// The 6x6 diagonal block b (36, row-major) of a CSR matrix of 6 rows per block (entries
// outside it ignored; a repeated entry counts once, the last).
inline void diagonal_blocks(const int32_t* indptr, const int32_t* indices, const double* data,
                            std::size_t b, double* a) {
    for (int k = 0; k < 36; ++k)
        a[k] = 0.0;
    for (int d = 0; d < 6; ++d) {
        const std::size_t row = 6 * b + d;
        for (int32_t q = indptr[row]; q < indptr[row + 1]; ++q) {
            const std::size_t col = static_cast<std::size_t>(indices[q]);
            if (col / 6 == b)
                a[6 * d + col % 6] = data[q];
        }
    }
}

// Inverses (n_blocks x 36, row-major) of the 6x6 diagonal blocks of a CSR matrix of
// 6 n_blocks rows (entries outside the diagonal blocks are ignored; a repeated entry
// counts once, the last). Throws std::domain_error naming the first singular block.
inline std::vector<double> block_jacobi_inverse(std::size_t n_blocks, const int32_t* indptr,
                                                const int32_t* indices, const double* data,
                                                int threads = 1) {
    std::vector<double> inv(36 * n_blocks);
    std::vector<char> singular(n_blocks, 0);
    parallel_for(n_blocks, threads, kMatvecGrain / 6, [&](std::size_t begin, std::size_t end) {
        double a[36];
        for (std::size_t b = begin; b < end; ++b) {
            diagonal_blocks(indptr, indices, data, b, a);
            singular[b] = !invert6(a, &inv[36 * b]);
        }
    });
    for (std::size_t b = 0; b < n_blocks; ++b)
        if (singular[b])
            throw std::domain_error("block-Jacobi preconditioner: diagonal block " +
                                    std::to_string(b) + " is singular");
    return inv;
}

// y_b = inv_b x_b for each block b of six entries (each entry summed over the block's
// columns in order).
inline void block_jacobi_apply(std::size_t n_blocks, const double* inv, const double* x, double* y,
                               int threads = 1) {
    parallel_for(n_blocks, threads, kMatvecGrain / 6, [&](std::size_t begin, std::size_t end) {
        for (std::size_t b = begin; b < end; ++b) {
            const double* m = inv + 36 * b;
            const double* xb = x + 6 * b;
            for (int d = 0; d < 6; ++d) {
                double sum = 0.0;
                for (int e = 0; e < 6; ++e)
                    sum += m[6 * d + e] * xb[e];
                y[6 * b + d] = sum;
            }
        }
    });
}

// Adds blocks[b] (n_blocks x 36, row-major) to the 6x6 diagonal blocks of a CSR matrix of
// 6 n_blocks rows whose structure holds them (the resistance assembly writes every
// diagonal block); false if an entry of a diagonal block is missing from the structure.
inline bool csr_add_diagonal_blocks(std::size_t n_blocks, const int32_t* indptr,
                                    const int32_t* indices, double* data, const double* blocks) {
    for (std::size_t b = 0; b < n_blocks; ++b)
        for (int d = 0; d < 6; ++d) {
            const std::size_t row = 6 * b + d;
            int found = 0;
            for (int32_t q = indptr[row]; q < indptr[row + 1]; ++q) {
                const std::size_t col = static_cast<std::size_t>(indices[q]);
                if (col / 6 == b) {
                    data[q] += blocks[36 * b + 6 * d + col % 6];
                    ++found;
                }
            }
            if (found != 6)
                return false;
        }
    return true;
}

// Solves A x = b, A symmetric positive definite in CSR form (6 n_blocks rows, per sphere
// v then w), by flexible CG preconditioned by the squeeze network: A's diagonal 6x6
// blocks plus the squeeze couplings between spheres (core/squeeze_network.hpp). x: in, the
// first guess (the previous step's solution); out, the solution. Stops at |b - A x| <=
// rtol |b| (or after max_iter iterations, converged = false). The products with A run on
// threads; the preconditioner's inner solve is serial. Throws std::domain_error if a
// diagonal block is singular.
inline ConjugateGradientResult
squeeze_network_cg(std::size_t n_blocks, const int32_t* indptr, const int32_t* indices,
                   const double* data, std::vector<SqueezeCoupling> couplings, const double* b,
                   double* x, double rtol, int max_iter, int threads = 1, double inner_rtol = 0.1) {
    const std::size_t dim = 6 * n_blocks;
    std::vector<double> diag(36 * n_blocks);
    for (std::size_t p = 0; p < n_blocks; ++p)
        diagonal_blocks(indptr, indices, data, p, &diag[36 * p]);
    SqueezeNetworkPreconditioner network;
    network.inner_rtol = inner_rtol;
    if (!network.prepare(diag.data(), n_blocks, std::move(couplings)))
        throw std::domain_error("squeeze-network preconditioner: a diagonal block is singular");
    SqueezeNetworkPreconditioner::Scratch scratch;
    auto apply = [&](const double* v, double* y) {
        csr_matvec(dim, indptr, indices, data, v, y, threads);
    };
    auto precondition = [&](const double* r, double* z) { return network.apply(r, z, scratch); };
    std::vector<double> solution(dim, 0.0), residual(b, b + dim);
    const ConjugateGradientResult out =
        conjugate_gradients(apply, precondition, solution, residual, x, rtol, max_iter, true);
    std::copy(solution.begin(), solution.end(), x);
    return out;
}

} // namespace confsusp
