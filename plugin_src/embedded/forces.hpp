// Force loops of the embedded engine over a pair list: all pair forces, torques and
// virials of the lubrication-repulsion model, and the sparse resistance matrix.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "box.hpp"
#include "core/pair_physics.hpp"
#include "pair_kernel.hpp"

namespace confsusp {

inline Vec3 load(const double* a, std::size_t k) { return {a[3 * k], a[3 * k + 1], a[3 * k + 2]}; }
inline void add_to(double* a, std::size_t k, const Vec3& v) {
    a[3 * k] += v.x;
    a[3 * k + 1] += v.y;
    a[3 * k + 2] += v.z;
}

struct ForceTotals {
    Tensor3 virial_hydro, virial_contact;
    long n_lubricated = 0, n_contacts = 0;
    double overlap_sum = 0.0, overlap_max = 0.0;
};

// Adds one pair's forces, torques, virials and counts (PairResult or FastPairResult).
template <class Result>
inline void accumulate_pair(const Result& res, std::size_t i, std::size_t j, const Vec3& r_ij,
                            ForceTotals& t, double* force_hydro, double* force_contact,
                            double* torque) {
    if (res.in_contact) {
        ++t.n_contacts;
        t.overlap_sum += res.overlap;
        t.overlap_max = std::max(t.overlap_max, res.overlap);
        add_to(force_contact, i, res.force_contact_i);
        add_to(force_contact, j, -res.force_contact_i);
        add_outer(t.virial_contact, r_ij, res.force_contact_i);
    }
    if (res.lubricated) {
        ++t.n_lubricated;
        add_to(force_hydro, i, res.force_hydro_i);
        add_to(force_hydro, j, -res.force_hydro_i);
        add_to(torque, i, res.torque_i);
        add_to(torque, j, res.torque_j);
        add_outer(t.virial_hydro, r_ij, res.force_hydro_i);
    }
}

// Number of particles the pair list refers to (largest index + 1).
inline std::size_t n_particles_of(const int32_t* pi, const int32_t* pj, std::size_t npairs) {
    int32_t m = -1;
    for (std::size_t k = 0; k < npairs; ++k)
        m = std::max(m, std::max(pi[k], pj[k]));
    return static_cast<std::size_t>(m + 1);
}

// Accumulates into force_hydro, force_contact, torque (each 3N, zeroed by the caller).
// n_particles: the length of radius (0: the largest index in the pair list + 1).
inline ForceTotals compute_pair_forces(const double* pos, const double* vel, const double* omega,
                                       const double* radius, const Box& box, const int32_t* pi,
                                       const int32_t* pj, std::size_t npairs,
                                       const LubricationParams& lub, const ContactParams& con,
                                       bool with_lubrication, double* force_hydro,
                                       double* force_contact, double* torque,
                                       std::size_t n_particles = 0) {
    ForceTotals t;
    if (n_particles == 0)
        n_particles = n_particles_of(pi, pj, npairs);
    const PairTypeTable table(radius, n_particles, lub, with_lubrication);
    if (table.usable()) {
        FastPairResult res;
        for (std::size_t k = 0; k < npairs; ++k) {
            const std::size_t i = pi[k], j = pj[k];
            Vec3 r_ij = load(pos, i) - load(pos, j);
            const int crossings = box.minimum_image(r_ij);
            Vec3 v_j = load(vel, j);
            v_j.x += static_cast<double>(crossings) * box.velocity_jump;
            const PairTypeConstants& c = table.get(i, j);
            if (with_lubrication)
                fast_pair<true>(r_ij, c, load(vel, i), v_j, load(omega, i), load(omega, j), lub,
                                con, res);
            else
                fast_pair<false>(r_ij, c, load(vel, i), v_j, load(omega, i), load(omega, j), lub,
                                 con, res);
            accumulate_pair(res, i, j, r_ij, t, force_hydro, force_contact, torque);
        }
        return t;
    }
    CoefficientCache cache;
    for (std::size_t k = 0; k < npairs; ++k) {
        const std::size_t i = pi[k], j = pj[k];
        Vec3 r_ij = load(pos, i) - load(pos, j);
        const int crossings = box.minimum_image(r_ij);
        Vec3 v_j = load(vel, j);
        // j's image at y_j + crossings * Ly moves with the flow there
        v_j.x += static_cast<double>(crossings) * box.velocity_jump;
        const PairResult res =
            pair_interaction(r_ij, radius[i], radius[j], load(vel, i), v_j, load(omega, i),
                             load(omega, j), lub, con, with_lubrication, &cache);
        accumulate_pair(res, i, j, r_ij, t, force_hydro, force_contact, torque);
    }
    return t;
}

// Scalar CSR (int32 indices, both triangles) of the 6M x 6M resistance matrix of the
// mobile particles (mobile_index[k] = row block of particle k, or -1 if its velocity is
// prescribed). Degrees of freedom per particle: (vx, vy, vz, wx, wy, wz). An isolated-
// sphere drag `self_drag` * (6 pi eta a, 8 pi eta a^3) is added on the diagonal.
struct CSRMatrix {
    int64_t n = 0;
    std::vector<int32_t> indptr, indices;
    std::vector<double> data;
};

inline CSRMatrix assemble_resistance(const double* pos, const double* radius, const Box& box,
                                     const int32_t* pi, const int32_t* pj, std::size_t npairs,
                                     const LubricationParams& lub, const int32_t* mobile_index,
                                     std::size_t n_particles, double self_drag) {
    int32_t n_mobile = 0;
    for (std::size_t k = 0; k < n_particles; ++k)
        n_mobile = std::max(n_mobile, mobile_index[k] + 1);

    // Lubricated pairs and their blocks.
    struct Entry {
        int32_t row, col; // block indices
        double block[36];
    };
    std::vector<Entry> entries;
    entries.reserve(2 * npairs + n_mobile);
    std::vector<double> diag(static_cast<std::size_t>(n_mobile) * 36, 0.0);
    for (std::size_t k = 0; k < npairs; ++k) {
        const std::size_t i = pi[k], j = pj[k];
        const int32_t bi = mobile_index[i], bj = mobile_index[j];
        if (bi < 0 && bj < 0)
            continue;
        Vec3 r_ij = load(pos, i) - load(pos, j);
        box.minimum_image(r_ij);
        const PairGeometry g = lubrication_geometry(r_ij, radius[i], radius[j], lub);
        if (!g.active)
            continue;
        const PairBlocks b = pair_blocks(g, pair_resistance(lub, radius[i], radius[j], g.h_eff));
        double ii[36], ij[36], ji[36], jj[36];
        pair_resistance_blocks(g, b, lub.viscosity, ii, ij, ji, jj);
        if (bi >= 0)
            for (int q = 0; q < 36; ++q)
                diag[36 * bi + q] += ii[q];
        if (bj >= 0)
            for (int q = 0; q < 36; ++q)
                diag[36 * bj + q] += jj[q];
        if (bi >= 0 && bj >= 0) {
            Entry e1{bi, bj, {}}, e2{bj, bi, {}};
            std::copy(ij, ij + 36, e1.block);
            std::copy(ji, ji + 36, e2.block);
            entries.push_back(e1);
            entries.push_back(e2);
        }
    }
    for (std::size_t k = 0; k < n_particles; ++k) {
        const int32_t b = mobile_index[k];
        if (b < 0)
            continue;
        const double a = radius[k];
        for (int d = 0; d < 3; ++d) {
            diag[36 * b + 7 * d] += self_drag * 6.0 * kPi * lub.viscosity * a;
            diag[36 * b + 7 * (d + 3)] += self_drag * 8.0 * kPi * lub.viscosity * a * a * a;
        }
    }
    // Block rows: the diagonal block followed by the off-diagonal blocks sorted by column;
    // blocks of the same (row, col) (a pair met twice through periodic images) are summed.
    std::vector<int32_t> row_count(n_mobile + 1, 0);
    for (const Entry& e : entries)
        ++row_count[e.row + 1];
    for (int32_t r = 0; r < n_mobile; ++r)
        row_count[r + 1] += row_count[r];
    std::vector<int32_t> order(entries.size());
    {
        std::vector<int32_t> fill(row_count.begin(), row_count.end() - 1);
        for (std::size_t q = 0; q < entries.size(); ++q)
            order[fill[entries[q].row]++] = static_cast<int32_t>(q);
    }
    CSRMatrix m;
    m.n = 6 * static_cast<int64_t>(n_mobile);
    m.indptr.assign(static_cast<std::size_t>(m.n) + 1, 0);
    std::vector<std::pair<int32_t, const double*>> cols;
    std::vector<double> merged;
    for (int32_t r = 0; r < n_mobile; ++r) {
        cols.clear();
        cols.emplace_back(r, &diag[36 * static_cast<std::size_t>(r)]);
        for (int32_t q = row_count[r]; q < row_count[r + 1]; ++q)
            cols.emplace_back(entries[order[q]].col, entries[order[q]].block);
        std::sort(cols.begin(), cols.end(),
                  [](const auto& x, const auto& y) { return x.first < y.first; });
        // merge duplicates
        std::vector<std::pair<int32_t, std::vector<double>>> row_blocks;
        for (const auto& c : cols) {
            if (!row_blocks.empty() && row_blocks.back().first == c.first) {
                for (int q = 0; q < 36; ++q)
                    row_blocks.back().second[q] += c.second[q];
            } else {
                row_blocks.emplace_back(c.first, std::vector<double>(c.second, c.second + 36));
            }
        }
        for (int d = 0; d < 6; ++d) {
            const int64_t row = 6 * static_cast<int64_t>(r) + d;
            for (const auto& rb : row_blocks)
                for (int e = 0; e < 6; ++e) {
                    m.indices.push_back(6 * rb.first + e);
                    m.data.push_back(rb.second[6 * d + e]);
                }
            m.indptr[row + 1] = static_cast<int32_t>(m.indices.size());
        }
    }
    return m;
}

} // namespace confsusp
