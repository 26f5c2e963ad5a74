// Gaussian-window spreading and gathering of the spectral-Ewald reciprocal mobility
// (hoomd_confsusp/stokesian/spectral_ewald.py has the method and the accuracy).
//
// Each particle j carries the window w(delta) = exp(-|delta|^2 / (2 sigma^2)), delta_d =
// g_d - u_jd the offset (grid spacings) of grid point g from the particle's position u_j
// in grid units, truncated to |delta| <= radius inside the support cube of `support`
// points per direction starting at ceil(u_j - support/2), and its Cartesian gradient
// d_a w = q_a w with q_a = -sum_d cd[a][d] delta_d (cd = H^-1 M / sigma^2, H the lattice
// matrix). The four basis functions (w, d_x w, d_y w, d_z w) of a particle weight six
// field components:
//
//     spread:  field_c(g) += sum_j sum_beta basis_jbeta(g) coeff_j[beta][c],
//     gather:  y_j[beta][c] = sum_g basis_jbeta(g) field_c(g),
//
// the exact transposes of each other, so the gridded operator stays symmetric. The
// gradient's weights are folded into three vectors per particle (spread) or into sums
// over each grid row (gather), so a grid point costs two or three multiply-adds per
// component, on contiguous memory, instead of the four stored values per point that a
// sparse window matrix streams from memory. The fields are point-major, the six components
// of a grid point together: field[6 ((i0 M1 + i1) M2 + i2) + c] (measured: 10-20 % faster
// than component-major storage for the spreading, the FFTs about as fast).
// The loops are serial and visit the particles and their points in a fixed order.
#pragma once

#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace confsusp {

struct GaussianWindowGrid {
    long size[3] = {0, 0, 0}; // M_0, M_1, M_2
    double sigma = 1.0;       // window width (grid spacings)
    double radius = 0.0;      // spherical cut-off (grid spacings)
    int support = 0;          // points of the support cube per direction
    double cd[3][3] = {};     // d_a w = -sum_d cd[a][d] delta_d w

    std::size_t points() const {
        return static_cast<std::size_t>(size[0]) * static_cast<std::size_t>(size[1]) *
               static_cast<std::size_t>(size[2]);
    }
};

namespace gaussian_window_detail {

// One particle's window along each direction: delta[d][k], the 1D Gaussians w1[d][k] and
// the wrapped grid indices index[d][k], for k < support.
struct ParticleWindow {
    std::vector<double> delta[3], w1[3];
    std::vector<long> index[3];

    void set(const GaussianWindowGrid& g, const double* u) {
        const int P = g.support;
        const double inv_two_s2 = 1.0 / (2.0 * g.sigma * g.sigma);
        for (int d = 0; d < 3; ++d) {
            delta[d].resize(P);
            w1[d].resize(P);
            index[d].resize(P);
            const long first = static_cast<long>(std::ceil(u[d] - 0.5 * P));
            const long M = g.size[d];
            for (int k = 0; k < P; ++k) {
                const double dd = static_cast<double>(first + k) - u[d];
                delta[d][k] = dd;
                w1[d][k] = std::exp(-(dd * dd) * inv_two_s2);
                index[d][k] = ((first + k) % M + M) % M;
            }
        }
    }
};

// Calls row(flat, wxy, dx, dy, k_lo, k_hi) for every (x, y) row of the support cube that
// the particle's truncated window cuts, in lexicographic order: its points are k in
// [k_lo, k_hi), at flat + index[2][k] - index[2][k_lo] while the z index does not wrap
// (rows that wrap are split in two calls). The points kept are those with dx^2 + dy^2 +
// dz^2 <= radius^2, a contiguous range of k (dz grows with k).
template <class Row>
inline void for_each_row(const GaussianWindowGrid& g, const ParticleWindow& pw, Row&& row) {
    const int P = g.support;
    const double r2 = g.radius * g.radius;
    const long M1 = g.size[1], M2 = g.size[2];
    const std::vector<double>& dz = pw.delta[2];
    const std::vector<long>& iz = pw.index[2];
    for (int i = 0; i < P; ++i) {
        const double dx = pw.delta[0][i], dx2 = dx * dx;
        if (dx2 > r2)
            continue;
        for (int j = 0; j < P; ++j) {
            const double dy = pw.delta[1][j], dxy2 = dx2 + dy * dy;
            if (dxy2 > r2)
                continue;
            int lo = 0, hi = P;
            while (lo < hi && dxy2 + dz[lo] * dz[lo] > r2)
                ++lo;
            while (hi > lo && dxy2 + dz[hi - 1] * dz[hi - 1] > r2)
                --hi;
            if (lo == hi)
                continue;
            const double wxy = pw.w1[0][i] * pw.w1[1][j];
            const std::size_t base =
                static_cast<std::size_t>((pw.index[0][i] * M1 + pw.index[1][j]) * M2);
            int a = lo;
            for (int k = lo + 1; k <= hi; ++k)
                if (k == hi || iz[k] < iz[k - 1]) { // the end of the row or a wrap in z
                    row(base + static_cast<std::size_t>(iz[a]), wxy, dx, dy, a, k);
                    a = k;
                }
        }
    }
}

} // namespace gaussian_window_detail

// Number of grid points in the truncated windows of n particles (positions u, n x 3,
// grid units).
inline std::size_t gaussian_window_points(const GaussianWindowGrid& g, std::size_t n,
                                          const double* u) {
    gaussian_window_detail::ParticleWindow pw;
    std::size_t total = 0;
    for (std::size_t j = 0; j < n; ++j) {
        pw.set(g, &u[3 * j]);
        gaussian_window_detail::for_each_row(
            g, pw, [&](std::size_t, double, double, double, int lo, int hi) { total += hi - lo; });
    }
    return total;
}

// field (points x 6, zeroed here) = sum over particles of their windows weighted by
// coeff (n x 4 x 6: basis function, component), particles in the order given.
inline void gaussian_window_spread(const GaussianWindowGrid& g, std::size_t n, const double* u,
                                   const double* coeff, double* field) {
    const std::size_t m = g.points();
    for (std::size_t q = 0; q < 6 * m; ++q)
        field[q] = 0.0;
    gaussian_window_detail::ParticleWindow pw;
    for (std::size_t j = 0; j < n; ++j) {
        pw.set(g, &u[3 * j]);
        const double* cf = &coeff[24 * j];
        double e[3][6]; // e_d = -sum_a cd[a][d] c_{1+a}: the gradient's weight per delta_d
        for (int d = 0; d < 3; ++d)
            for (int c = 0; c < 6; ++c)
                e[d][c] =
                    -(g.cd[0][d] * cf[6 + c] + g.cd[1][d] * cf[12 + c] + g.cd[2][d] * cf[18 + c]);
        const double* wz = pw.w1[2].data();
        const double* dz = pw.delta[2].data();
        gaussian_window_detail::for_each_row(
            g, pw, [&](std::size_t flat, double wxy, double dx, double dy, int lo, int hi) {
                double row[6];
                for (int c = 0; c < 6; ++c)
                    row[c] = cf[c] + dx * e[0][c] + dy * e[1][c];
                double* out = &field[6 * flat] - 6 * lo;
                for (int k = lo; k < hi; ++k) {
                    const double w = wxy * wz[k];
                    for (int c = 0; c < 6; ++c)
                        out[6 * k + c] += w * (row[c] + dz[k] * e[2][c]);
                }
            });
    }
}

// y (n x 4 x 6) = the integrals of field (points x 6) against each particle's four
// basis functions.
inline void gaussian_window_gather(const GaussianWindowGrid& g, std::size_t n, const double* u,
                                   const double* field, double* y) {
    const std::size_t m = g.points();
    gaussian_window_detail::ParticleWindow pw;
    for (std::size_t j = 0; j < n; ++j) {
        pw.set(g, &u[3 * j]);
        double s0[6] = {}, s[3][6] = {}; // sum w f and sum w delta_d f
        const double* wz = pw.w1[2].data();
        const double* dz = pw.delta[2].data();
        gaussian_window_detail::for_each_row(
            g, pw, [&](std::size_t flat, double wxy, double dx, double dy, int lo, int hi) {
                const double* f = &field[6 * flat] - 6 * lo;
                double r0[6] = {}, rz[6] = {}; // the row's sum w_z f and sum w_z dz f
                for (int k = lo; k < hi; ++k)
                    for (int c = 0; c < 6; ++c) {
                        const double wf = wz[k] * f[6 * k + c];
                        r0[c] += wf;
                        rz[c] += dz[k] * wf;
                    }
                for (int c = 0; c < 6; ++c) {
                    const double r = wxy * r0[c];
                    s0[c] += r;
                    s[0][c] += dx * r;
                    s[1][c] += dy * r;
                    s[2][c] += wxy * rz[c];
                }
            });
        double* out = &y[24 * j];
        for (int k = 0; k < 6; ++k) {
            out[k] = s0[k];
            for (int a = 0; a < 3; ++a)
                out[6 * (1 + a) + k] =
                    -(g.cd[a][0] * s[0][k] + g.cd[a][1] * s[1][k] + g.cd[a][2] * s[2][k]);
        }
    }
}

// The k-space step of the reciprocal mobility on the spread fields' transform (modes x 6,
// complex; g = components 0-2, h = 3-5): with src = g - (k^2/6) h projected off khat and
// scaled by mult, g <- src and h <- -(k^2/6) src. mult, k2_6 and
// khat (modes x 3) are the multiplier's factors (zero outside the cut-off).
inline void reciprocal_multiply(std::size_t modes, const double* mult, const double* k2_6,
                                const double* khat, std::complex<double>* field) {
    for (std::size_t q = 0; q < modes; ++q) {
        std::complex<double>* f[6];
        for (int c = 0; c < 6; ++c)
            f[c] = &field[6 * q + c];
        if (mult[q] == 0.0) {
            for (int c = 0; c < 6; ++c)
                *f[c] = 0.0;
            continue;
        }
        const double* kh = &khat[3 * q];
        std::complex<double> src[3];
        for (int a = 0; a < 3; ++a)
            src[a] = *f[a] - k2_6[q] * *f[3 + a];
        const std::complex<double> along = kh[0] * src[0] + kh[1] * src[1] + kh[2] * src[2];
        for (int a = 0; a < 3; ++a) {
            src[a] = (src[a] - kh[a] * along) * mult[q];
            *f[a] = src[a];
            *f[3 + a] = src[a] * (-k2_6[q]);
        }
    }
}

} // namespace confsusp
