// Cell grid for the overlap test of trial insertions (grand-canonical exchange, see
// core/grand_canonical.hpp). Unlike the pair list of neighbor.hpp it answers point
// queries ("does a sphere of radius a at x overlap any sphere?") and is updated in place
// as particles are inserted and deleted. Cells are at least `width` wide along each axis
// (the largest contact distance), so every sphere that can touch a trial sphere sits in
// one of the 3 x 3 x 3 cells around it; along a Lees-Edwards boundary in y, whose images
// are shifted in x, the whole x row is scanned. Axes with fewer than three cells list each
// cell once. Distances use the box's minimum image, so the answer does not depend on the
// grid, only the work does.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "box.hpp"
#include "core/vec3.hpp"
#include "neighbor.hpp"

namespace confsusp {

class ExchangeGrid {
  public:
    // y_lo, y_hi: the slab's y range (ignored for a Lees-Edwards box, periodic in y).
    void build(const double* pos, std::size_t n, const Box& box, double y_lo, double y_hi,
               double width) {
        box_ = box;
        for (int ax = 0; ax < 3; ++ax) {
            const bool per = ax != 1 || box.periodic_y();
            const double lo = per ? -0.5 * box.L[ax] : y_lo;
            const double extent = per ? box.L[ax] : std::max(y_hi - y_lo, width);
            ncell_[ax] = std::max(1L, std::min(static_cast<long>(extent / width), 1L << 10));
            origin_[ax] = lo;
            width_[ax] = extent / static_cast<double>(ncell_[ax]);
        }
        coarsen_cells(ncell_, width_, n);
        cells_.assign(static_cast<std::size_t>(ncell_[0] * ncell_[1] * ncell_[2]), {});
        cell_of_.assign(n, 0);
        for (std::size_t k = 0; k < n; ++k)
            add(static_cast<int32_t>(k), &pos[3 * k]);
    }

    void add(int32_t k, const double* x) {
        const long c = cell(x);
        if (static_cast<std::size_t>(k) >= cell_of_.size())
            cell_of_.resize(static_cast<std::size_t>(k) + 1);
        cell_of_[k] = c;
        cells_[c].push_back(k);
    }

    void remove(int32_t k) {
        auto& v = cells_[cell_of_[k]];
        auto it = std::find(v.begin(), v.end(), k);
        *it = v.back();
        v.pop_back();
    }

    // Particle `from` is now stored at index `to` (after a swap-with-last deletion).
    void relabel(int32_t from, int32_t to) {
        auto& v = cells_[cell_of_[from]];
        *std::find(v.begin(), v.end(), from) = to;
        cell_of_[to] = cell_of_[from];
    }

    // Does a sphere of radius a at x overlap (centre distance < a + a_j) any listed sphere?
    bool overlaps(const double* x, double a, const double* pos, const double* radius) const {
        long c[3];
        cell_index(x, c);
        long ys[3];
        bool y_wraps[3];
        const int ny = neighbours(1, c[1], ys, y_wraps);
        long zs[3];
        bool z_wraps[3];
        const int nz = neighbours(2, c[2], zs, z_wraps);
        long xs[3];
        bool x_wraps[3];
        const int nx = neighbours(0, c[0], xs, x_wraps);
        for (int iy = 0; iy < ny; ++iy) {
            const bool all_x = box_.periodic_y() && y_wraps[iy] && box_.x_offset != 0.0;
            for (int iz = 0; iz < nz; ++iz) {
                const long row = (ys[iy] * ncell_[2] + zs[iz]) * ncell_[0];
                const int count = all_x ? static_cast<int>(ncell_[0]) : nx;
                for (int ix = 0; ix < count; ++ix) {
                    const long cx = all_x ? ix : xs[ix];
                    for (int32_t j : cells_[row + cx]) {
                        Vec3 d{x[0] - pos[3 * j], x[1] - pos[3 * j + 1], x[2] - pos[3 * j + 2]};
                        box_.minimum_image(d);
                        const double s = a + radius[j];
                        if (dot(d, d) < s * s)
                            return true;
                    }
                }
            }
        }
        return false;
    }

  private:
    void cell_index(const double* x, long* c) const {
        for (int ax = 0; ax < 3; ++ax) {
            const double f = std::floor((x[ax] - origin_[ax]) / width_[ax]);
            const long k = static_cast<long>(std::max(-1e9, std::min(f, 1e9)));
            const long n = ncell_[ax];
            if (ax != 1 || box_.periodic_y())
                c[ax] = ((k % n) + n) % n; // periodic: the cell of the wrapped position
            else
                c[ax] = std::max(0L, std::min(k, n - 1)); // slab y: the nearest cell
        }
    }

    long cell(const double* x) const {
        long c[3];
        cell_index(x, c);
        return (c[1] * ncell_[2] + c[2]) * ncell_[0] + c[0];
    }

    // The distinct cells next to cell k along axis ax (periodic: wrapped, with a flag for
    // the ones reached across the boundary; slab y: clipped to the grid).
    int neighbours(int ax, long k, long* out, bool* wraps) const {
        const long n = ncell_[ax];
        const bool per = ax != 1 || box_.periodic_y();
        int m = 0;
        for (long d = -1; d <= 1; ++d) {
            long j = k + d;
            bool w = false;
            if (j < 0 || j >= n) {
                if (!per)
                    continue;
                j = (j + n) % n;
                w = true;
            }
            bool seen = false;
            for (int q = 0; q < m; ++q)
                if (out[q] == j) {
                    wraps[q] = wraps[q] || w;
                    seen = true;
                }
            if (!seen) {
                out[m] = j;
                wraps[m] = w;
                ++m;
            }
        }
        return m;
    }

    Box box_;
    long ncell_[3] = {1, 1, 1};
    double origin_[3] = {0.0, 0.0, 0.0};
    double width_[3] = {1.0, 1.0, 1.0};
    std::vector<std::vector<int32_t>> cells_;
    std::vector<long> cell_of_;
};

} // namespace confsusp
