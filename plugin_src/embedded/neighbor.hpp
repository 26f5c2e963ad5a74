// Cell-list pair search for polydisperse spheres in a slab or a Lees-Edwards box.
// A pair (i < j) is listed when |r_ij| < a_i + a_j + gap_cut(a_i, a_j), with
// gap_cut = range * scale(a_i, a_j) + skin. Cells are at least as wide as the
// largest cut-off; each cell is compared with half of its 3 x 3 x 3 neighbours (in the
// layer above, the 3 or 4 x cells that overlap it once a Lees-Edwards offset is undone).
// Consecutive cells of one row at the same image are scanned as one contiguous range of
// the cell-sorted particles (5 ranges per cell instead of 14 cells in the interior).
// Each (cell, image) combination is tested explicitly, so a box at least two cut-offs
// wide along each periodic axis never counts a pair twice.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "box.hpp"
#include "core/lubrication.hpp"
#include "core/parallel.hpp"

namespace confsusp {

struct NeighborParams {
    double range = 0.1;    // lubrication range in units of the gap scale (h_max)
    GapScale gap_scale = GapScale::ReducedRadius;
    double skin = 0.0;     // extra gap, same length unit as positions
};

inline double floor_mod(double x, double L) {
    // already in [0, L): fmod would return x itself (exactly); skip the slow library call
    if (x >= 0.0 && x < L)
        return x;
    double r = std::fmod(x, L);
    if (r < 0.0)
        r += L;
    if (r >= L)
        r -= L;
    return r;
}

inline long floor_div(long k, long n) {
    // the stencils only reach one box length beyond the grid: avoid the division there
    if (k >= 0 && k < n)
        return 0;
    if (k < 0 && k >= -n)
        return -1;
    if (k >= n && k < 2 * n)
        return 1;
    return k >= 0 ? k / n : -((-k + n - 1) / n);
}

// Coarsen a cell grid (ncell cells of width `width` per axis) where a sparse system of n
// particles would otherwise allocate far more cells than particles: halve the axis with
// the most cells until there are at most 8 n + 64 (cells only get wider).
inline void coarsen_cells(long* ncell, double* width, std::size_t n) {
    while (ncell[0] * ncell[1] * ncell[2] > 8 * static_cast<long>(n) + 64) {
        int ax = 0;
        for (int k = 1; k < 3; ++k)
            if (ncell[k] > ncell[ax])
                ax = k;
        const double extent = width[ax] * static_cast<double>(ncell[ax]);
        ncell[ax] = std::max(1L, ncell[ax] / 2);
        width[ax] = extent / static_cast<double>(ncell[ax]);
    }
}

struct PairList {
    std::vector<int32_t> i, j;
};

// Particles per block below which the pair search stays on the calling thread.
constexpr std::size_t kNeighborGrain = 512;

// threads: at most this many threads; the list (its order too) does not depend on it.
inline PairList build_pairs(const double* pos, const double* radius, std::size_t n, const Box& box,
                            const NeighborParams& p, int threads = 1) {
    PairList out;
    if (n == 0)
        return out;
    double a_max = 0.0;
    for (std::size_t k = 0; k < n; ++k)
        a_max = std::max(a_max, radius[k]);
    const double scale_max = gap_scale_length(p.gap_scale, a_max, a_max);
    const double r_cut = 2.0 * a_max + p.range * scale_max + p.skin;

    for (int ax : {0, 2}) {
        if (box.L[ax] < 2.0 * r_cut)
            throw std::invalid_argument("box: L" + std::string(ax == 0 ? "x" : "z") + " = " +
                                        std::to_string(box.L[ax]) +
                                        " is smaller than twice the pair cut-off " +
                                        std::to_string(r_cut) + "; enlarge the box");
    }
    if (box.periodic_y() && box.L[1] < 2.0 * r_cut)
        throw std::invalid_argument("box: Ly = " + std::to_string(box.L[1]) +
                                    " is smaller than twice the pair cut-off " +
                                    std::to_string(r_cut) + "; enlarge the box");

    // Grid geometry: origin, cell width, cell count per axis.
    double origin[3], width[3];
    long ncell[3];
    for (int ax = 0; ax < 3; ++ax) {
        if (ax == 1 && !box.periodic_y()) {
            double lo = pos[1], hi = pos[1];
            for (std::size_t k = 0; k < n; ++k) {
                lo = std::min(lo, pos[3 * k + 1]);
                hi = std::max(hi, pos[3 * k + 1]);
            }
            const double extent = std::max(hi - lo, r_cut);
            ncell[ax] = std::max(1L, static_cast<long>(extent / r_cut));
            ncell[ax] = std::min(ncell[ax], 1L << 20);
            origin[ax] = lo;
            width[ax] = extent / static_cast<double>(ncell[ax]) * (1.0 + 1e-12);
        } else {
            ncell[ax] = std::max(1L, static_cast<long>(box.L[ax] / r_cut));
            ncell[ax] = std::min(ncell[ax], 1L << 20);
            origin[ax] = -0.5 * box.L[ax];
            width[ax] = box.L[ax] / static_cast<double>(ncell[ax]);
        }
    }
    coarsen_cells(ncell, width, n);
    auto periodic = [&](int ax) { return ax != 1 || box.periodic_y(); };

    // Wrapped coordinates and cell of every particle.
    std::vector<long> cell(n);
    std::vector<double> w(3 * n);
    for (std::size_t k = 0; k < n; ++k) {
        long c[3];
        for (int ax = 0; ax < 3; ++ax) {
            double x = pos[3 * k + ax];
            if (periodic(ax))
                x = origin[ax] + floor_mod(x - origin[ax], box.L[ax]);
            w[3 * k + ax] = x;
            c[ax] = std::min(ncell[ax] - 1,
                             std::max(0L, static_cast<long>((x - origin[ax]) / width[ax])));
        }
        cell[k] = (c[1] * ncell[2] + c[2]) * ncell[0] + c[0];
    }
    // Counting sort into cells; particle data stored contiguously in cell order.
    const long total = ncell[0] * ncell[1] * ncell[2];
    std::vector<int32_t> start(total + 1, 0);
    for (std::size_t k = 0; k < n; ++k)
        ++start[cell[k] + 1];
    for (long c = 0; c < total; ++c)
        start[c + 1] += start[c];
    struct Sorted {
        double x, y, z, r;
        int32_t index;
        int32_t species; // index into the radius table (or -1: too many species)
    };
    // Species (distinct radii) and the squared cut-off of each species pair, evaluated
    // with the same expression as per candidate below (so bitwise the same values).
    constexpr int kMaxSpecies = 8;
    double species_radius[kMaxSpecies];
    int n_species = 0;
    bool by_species = true;
    std::vector<int32_t> species(n);
    for (std::size_t k = 0; k < n && by_species; ++k) {
        int s = 0;
        while (s < n_species && species_radius[s] != radius[k])
            ++s;
        if (s == n_species) {
            if (n_species == kMaxSpecies) {
                by_species = false;
                break;
            }
            species_radius[n_species++] = radius[k];
        }
        species[k] = s;
    }
    const bool reduced = p.gap_scale == GapScale::ReducedRadius;
    auto cutoff2 = [&](double ra, double rb) {
        const double sum = ra + rb;
        const double scale = reduced ? ra * rb / sum : 0.5 * sum;
        const double rc = sum + p.range * scale + p.skin;
        return rc * rc;
    };
    double rc2_table[kMaxSpecies * kMaxSpecies];
    if (by_species)
        for (int a = 0; a < n_species; ++a)
            for (int b = 0; b < n_species; ++b)
                rc2_table[kMaxSpecies * a + b] = cutoff2(species_radius[a], species_radius[b]);
    std::vector<Sorted> sorted(n);
    {
        std::vector<int32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t k = 0; k < n; ++k)
            sorted[fill[cell[k]]++] = {w[3 * k], w[3 * k + 1], w[3 * k + 2], radius[k],
                                       static_cast<int32_t>(k), by_species ? species[k] : -1};
    }

    // Test every particle of cell c against the sorted particles [b_begin, b_end) (one or
    // more consecutive cells of one row) seen at image (ix, iy, iz); `same` marks a range
    // that starts with c itself at the zero image, where each pair in c is met twice.
    // kOne: a single species, whose squared cut-off rc2_one is used for every candidate.
    // The pairs go to `buf`, grown ahead of each cell pair so that a candidate is written
    // unconditionally and kept by advancing `count` (no unpredictable branch).
    const bool one_species = by_species && n_species == 1;
    const double rc2_one = by_species ? rc2_table[0] : 0.0;
    auto scan = [&](auto one, PairList& buf, std::size_t& count, long c, int32_t b_begin,
                    int32_t b_end, double ix, double iy, double iz, bool same) {
        constexpr bool kOne = decltype(one)::value;
        const std::size_t na = static_cast<std::size_t>(start[c + 1] - start[c]);
        const std::size_t nb = static_cast<std::size_t>(b_end - b_begin);
        if (count + na * nb > buf.i.size()) {
            const std::size_t grow = std::max(2 * buf.i.size(), count + na * nb);
            buf.i.resize(grow);
            buf.j.resize(grow);
        }
        int32_t* oi = buf.i.data();
        int32_t* oj = buf.j.data();
        for (int32_t sa = start[c]; sa < start[c + 1]; ++sa) {
            const Sorted& A = sorted[sa];
            const double* rc2_row =
                (!kOne && by_species) ? rc2_table + kMaxSpecies * A.species : nullptr;
            for (int32_t sb = same ? sa + 1 : b_begin; sb < b_end; ++sb) {
                const Sorted& B = sorted[sb];
                const double dx = A.x - (B.x + ix);
                const double dy = A.y - (B.y + iy);
                const double dz = A.z - (B.z + iz);
                const double rc2 = kOne         ? rc2_one
                                   : by_species ? rc2_row[B.species]
                                                : cutoff2(A.r, B.r);
                oi[count] = std::min(A.index, B.index);
                oj[count] = std::max(A.index, B.index);
                count += (dx * dx + dy * dy + dz * dz < rc2) ? 1 : 0;
            }
        }
    };
    // The pairs of the cells [c_begin, c_end), in the order of the cells. Half stencil: from
    // each cell, its own cell, the next cell in x, the next row in z, and the whole next
    // layer in y (there the x range follows the Lees-Edwards offset), so that every pair of
    // cells (and image) is visited exactly once.
    auto scan_cells = [&](long c_begin, long c_end, PairList& buf, std::size_t& count) {
        for (long c = c_begin; c < c_end; ++c) {
            if (start[c] == start[c + 1])
                continue;
            const long cx = c % ncell[0], cz = (c / ncell[0]) % ncell[2];
            const long cy = c / (ncell[0] * ncell[2]);
            for (long dy = 0; dy <= 1; ++dy) {
                const long ky = cy + dy;
                long wrap_y = 0, ny = ky;
                if (box.periodic_y()) {
                    wrap_y = floor_div(ky, ncell[1]);
                    ny = ky - wrap_y * ncell[1];
                } else if (ky >= ncell[1]) {
                    continue;
                }
                const double shift_x = static_cast<double>(wrap_y) * box.x_offset;
                const double iy = static_cast<double>(wrap_y) * box.L[1];
                long xlo = cx - 1, xhi = cx + 1;
                if (dy == 1) {
                    // cells of the next layer that overlap this one, offset undone
                    const double cell_lo = origin[0] + static_cast<double>(cx) * width[0];
                    xlo = static_cast<long>(
                        std::floor((cell_lo - shift_x - r_cut - origin[0]) / width[0]));
                    xhi = static_cast<long>(
                        std::floor((cell_lo + width[0] - shift_x + r_cut - origin[0]) / width[0]));
                }
                for (long kz = (dy == 1 ? cz - 1 : cz); kz <= cz + 1; ++kz) {
                    const long wrap_z = floor_div(kz, ncell[2]);
                    const long nz = kz - wrap_z * ncell[2];
                    const double iz = static_cast<double>(wrap_z) * box.L[2];
                    const long x_first = (dy == 0 && kz == cz) ? cx : xlo;
                    const long row = (ny * ncell[2] + nz) * ncell[0];
                    // consecutive cells of the row at the same x image are contiguous
                    // in sorted order: one scan per such run of cells
                    for (long kx = x_first; kx <= xhi;) {
                        const long wrap_x = floor_div(kx, ncell[0]);
                        const long kx_last = std::min(xhi, (wrap_x + 1) * ncell[0] - 1);
                        const int32_t b_begin = start[row + kx - wrap_x * ncell[0]];
                        const int32_t b_end = start[row + kx_last - wrap_x * ncell[0] + 1];
                        const bool same = dy == 0 && kz == cz && kx == cx;
                        if (b_begin != b_end) {
                            const double ix = shift_x + static_cast<double>(wrap_x) * box.L[0];
                            if (one_species)
                                scan(std::true_type{}, buf, count, c, b_begin, b_end, ix, iy, iz,
                                     same);
                            else
                                scan(std::false_type{}, buf, count, c, b_begin, b_end, ix, iy, iz,
                                     same);
                        }
                        kx = kx_last + 1;
                    }
                }
            }
        }
    };
    // Threads: contiguous ranges of cells holding near-equal numbers of particles, each
    // with its own buffer, joined in the order of the cells (the serial order).
    const std::size_t blocks = parallel_blocks(n, threads, kNeighborGrain);
    std::size_t count = 0;
    if (blocks == 1) {
        out.i.resize(4 * n + 64);
        out.j.resize(4 * n + 64);
        scan_cells(0, total, out, count);
        out.i.resize(count);
        out.j.resize(count);
        return out;
    }
    std::vector<long> first_cell(blocks + 1, total);
    for (std::size_t b = 0; b < blocks; ++b)
        first_cell[b] = std::lower_bound(start.begin(), start.begin() + total,
                                         static_cast<int32_t>(part_begin(n, blocks, b))) -
                        start.begin();
    std::vector<PairList> parts(blocks);
    std::vector<std::size_t> counts(blocks, 0);
    parallel_tasks(blocks, threads, [&](std::size_t b) {
        const std::size_t share =
            static_cast<std::size_t>(start[first_cell[b + 1]] - start[first_cell[b]]);
        parts[b].i.resize(4 * share + 64);
        parts[b].j.resize(4 * share + 64);
        scan_cells(first_cell[b], first_cell[b + 1], parts[b], counts[b]);
    });
    for (std::size_t b = 0; b < blocks; ++b)
        count += counts[b];
    out.i.resize(count);
    out.j.resize(count);
    std::size_t at = 0;
    for (std::size_t b = 0; b < blocks; ++b) {
        std::copy(parts[b].i.begin(), parts[b].i.begin() + counts[b], out.i.begin() + at);
        std::copy(parts[b].j.begin(), parts[b].j.begin() + counts[b], out.j.begin() + at);
        at += counts[b];
    }
    return out;
}

} // namespace confsusp
