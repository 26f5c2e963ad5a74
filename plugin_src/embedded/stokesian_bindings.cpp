// Bindings of the Stokesian part (see module.cpp): the Gaussian-window spreading and
// gathering and the k-space step of the spectral-Ewald reciprocal mobility
// (core/gaussian_window.hpp; hoomd_confsusp/stokesian/spectral_ewald.py drives them and
// checks the arguments; the checks here keep bad input from crashing the interpreter).
#include <cmath>
#include <complex>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include "checks.hpp"
#include "core/gaussian_window.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace confsusp;
using confsusp::bindings::Array1;
using confsusp::bindings::Array2;
using confsusp::bindings::check_rows;
using confsusp::bindings::to_numpy;

namespace {

using Grid3 = nb::ndarray<const int64_t, nb::shape<3>, nb::c_contig, nb::device::cpu>;
using Matrix3 = nb::ndarray<const double, nb::shape<3, 3>, nb::c_contig, nb::device::cpu>;
using Coeff = nb::ndarray<const double, nb::ndim<3>, nb::c_contig, nb::device::cpu>;
using Field = nb::ndarray<const double, nb::ndim<4>, nb::c_contig, nb::device::cpu>;
using Mut1 = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

GaussianWindowGrid make_grid(const Grid3& size, double sigma, double radius, int support,
                             const Matrix3& cd) {
    GaussianWindowGrid g;
    for (int d = 0; d < 3; ++d) {
        g.size[d] = size.data()[d];
        if (g.size[d] < 1)
            throw std::invalid_argument("grid: sizes must be positive");
        if (support > g.size[d])
            throw std::invalid_argument("support: exceeds the grid size");
        for (int e = 0; e < 3; ++e) {
            g.cd[d][e] = cd.data()[3 * d + e];
            if (!std::isfinite(g.cd[d][e]))
                throw std::invalid_argument("cd: contains NaN or infinity");
        }
    }
    if (!(sigma > 0.0) || !std::isfinite(sigma))
        throw std::invalid_argument("sigma: must be positive and finite");
    if (!(radius >= 0.0) || std::isnan(radius))
        throw std::invalid_argument("radius: must be non-negative");
    if (support < 1)
        throw std::invalid_argument("support: must be at least 1");
    g.sigma = sigma;
    g.radius = radius;
    g.support = support;
    return g;
}

// Positions in grid units within a few cells of the grid (the Python side gives [0, M)):
// a huge coordinate would make the window's integer indices overflow.
void check_grid_units(const Array2& u, std::size_t n, const GaussianWindowGrid& g) {
    check_rows(u, n, "u");
    for (std::size_t j = 0; j < n; ++j)
        for (int d = 0; d < 3; ++d)
            if (std::fabs(u.data()[3 * j + d]) > 4.0 * static_cast<double>(g.size[d]))
                throw std::invalid_argument("u: positions must lie within the grid (grid units)");
}

} // namespace

void register_stokesian(nb::module_& m) {
    m.def(
        "gaussian_window_points",
        [](Array2 u, Grid3 size, double sigma, double radius, int support, Matrix3 cd) {
            const std::size_t n = u.shape(0);
            const GaussianWindowGrid g = make_grid(size, sigma, radius, support, cd);
            check_grid_units(u, n, g);
            nb::gil_scoped_release release;
            return gaussian_window_points(g, n, u.data());
        },
        "u"_a, "size"_a, "sigma"_a, "radius"_a, "support"_a, "cd"_a,
        "Grid points in the truncated Gaussian windows of particles at u (n, 3; grid units).");

    m.def(
        "gaussian_window_spread",
        [](Array2 u, Coeff coeff, Grid3 size, double sigma, double radius, int support,
           Matrix3 cd) {
            const std::size_t n = u.shape(0);
            if (coeff.shape(0) != n || coeff.shape(1) != 4 || coeff.shape(2) != 6)
                throw std::invalid_argument("coeff: expected shape (n, 4, 6)");
            const GaussianWindowGrid g = make_grid(size, sigma, radius, support, cd);
            check_grid_units(u, n, g);
            std::vector<double> field(6 * g.points());
            {
                nb::gil_scoped_release release;
                gaussian_window_spread(g, n, u.data(), coeff.data(), field.data());
            }
            return to_numpy(std::move(field), {static_cast<std::size_t>(g.size[0]),
                                               static_cast<std::size_t>(g.size[1]),
                                               static_cast<std::size_t>(g.size[2]), 6});
        },
        "u"_a, "coeff"_a, "size"_a, "sigma"_a, "radius"_a, "support"_a, "cd"_a,
        "Fields (M0, M1, M2, 6) spread from the particles' windows weighted by coeff (n, 4, 6).");

    m.def(
        "gaussian_window_gather",
        [](Array2 u, Field field, Grid3 size, double sigma, double radius, int support,
           Matrix3 cd) {
            const std::size_t n = u.shape(0);
            const GaussianWindowGrid g = make_grid(size, sigma, radius, support, cd);
            check_grid_units(u, n, g);
            if (static_cast<long>(field.shape(0)) != g.size[0] ||
                static_cast<long>(field.shape(1)) != g.size[1] ||
                static_cast<long>(field.shape(2)) != g.size[2] || field.shape(3) != 6)
                throw std::invalid_argument("field: expected shape (M0, M1, M2, 6)");
            std::vector<double> y(24 * n);
            {
                nb::gil_scoped_release release;
                gaussian_window_gather(g, n, u.data(), field.data(), y.data());
            }
            return to_numpy(std::move(y), {n, 4, 6});
        },
        "u"_a, "field"_a, "size"_a, "sigma"_a, "radius"_a, "support"_a, "cd"_a,
        "Integrals (n, 4, 6) of field (M0, M1, M2, 6) against the particles' window bases.");

    m.def(
        "reciprocal_multiply",
        [](Mut1 field, Array1 mult, Array1 k2_6, Array2 khat) {
            const std::size_t modes = mult.shape(0);
            if (k2_6.shape(0) != modes || khat.shape(0) != modes || khat.shape(1) != 3)
                throw std::invalid_argument("mult, k2_6, khat: expected (modes,), (modes,), "
                                            "(modes, 3)");
            if (field.shape(0) != 12 * modes)
                throw std::invalid_argument("field: expected the float64 view of modes x 6 "
                                            "complex values");
            nb::gil_scoped_release release;
            reciprocal_multiply(modes, mult.data(), k2_6.data(), khat.data(),
                                reinterpret_cast<std::complex<double>*>(field.data()));
        },
        "field"_a, "mult"_a, "k2_6"_a, "khat"_a,
        "In place on the float64 view of the spread fields' transform (modes x 6 complex).");
}
