// Shared helpers of the nanobind bindings: numpy output and the last-line-of-defence
// argument checks (the Python layer gives the named, user-facing messages).
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include "box.hpp"

namespace confsusp::bindings {

namespace nb = nanobind;

using Array2 = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Array1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Index1 = nb::ndarray<const int32_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

// Hand a vector to numpy without copying (the array owns it).
template <typename T>
nb::ndarray<nb::numpy, T> to_numpy(std::vector<T>&& v, std::initializer_list<size_t> shape) {
    auto* heap = new std::vector<T>(std::move(v));
    nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    return nb::ndarray<nb::numpy, T>(heap->data(), shape, owner);
}

// Threads of the compiled loops, set from Python (hoomd_confsusp.set_num_threads); the
// bindings pass it to the core's loops, whose results do not depend on it.
inline std::atomic<int>& thread_setting() {
    static std::atomic<int> threads{1};
    return threads;
}
inline int num_threads() {
    return thread_setting().load();
}

inline void check_shape_n3(std::size_t rows, std::size_t cols, std::size_t n, const char* name) {
    if (rows != n || cols != 3)
        throw std::invalid_argument(std::string(name) + ": expected shape (" + std::to_string(n) +
                                    ", 3)");
}

inline void check_rows(const Array2& a, std::size_t n, const char* name) {
    check_shape_n3(a.shape(0), a.shape(1), n, name);
    const double* p = a.data();
    for (std::size_t k = 0; k < 3 * n; ++k)
        if (!std::isfinite(p[k]))
            throw std::invalid_argument(std::string(name) + ": contains NaN or infinity");
}

inline std::size_t check_radii(const Array1& r) {
    const double* p = r.data();
    for (std::size_t k = 0; k < r.shape(0); ++k)
        if (!(p[k] > 0.0) || !std::isfinite(p[k]))
            throw std::invalid_argument("radii: every radius must be positive and finite");
    return r.shape(0);
}

inline Box make_box(int kind, double Lx, double Ly, double Lz, double x_offset, double velocity_jump) {
    if (kind != 0 && kind != 1)
        throw std::invalid_argument("box: kind must be 0 (slab) or 1 (Lees-Edwards)");
    Box b;
    b.kind = static_cast<BoxKind>(kind);
    b.L[0] = Lx;
    b.L[1] = Ly;
    b.L[2] = Lz;
    for (double L : {Lx, Lz})
        if (!(L > 0.0) || !std::isfinite(L))
            throw std::invalid_argument("box: lengths must be positive and finite");
    if (b.periodic_y() && (!(Ly > 0.0) || !std::isfinite(Ly)))
        throw std::invalid_argument("box: Ly must be positive and finite for Lees-Edwards");
    b.x_offset = x_offset;
    b.velocity_jump = velocity_jump;
    return b;
}

} // namespace confsusp::bindings
