// Force loops of the embedded engine over a pair list: all pair forces, torques and
// virials of the lubrication-repulsion model, and the sparse resistance matrix.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "box.hpp"
#include "core/pair_kernel.hpp"
#include "core/pair_physics.hpp"
#include "core/parallel.hpp"
#include "core/squeeze_network.hpp"

namespace confsusp {

struct ForceTotals {
    Tensor3 virial_hydro, virial_contact;
    long n_lubricated = 0, n_contacts = 0;
    double overlap_sum = 0.0, overlap_max = 0.0;
};

// Pairs per block below which a loop over pairs stays on the calling thread.
constexpr std::size_t kPairGrain = 512;

// A buffer of at least n elements that the calling thread keeps between calls, so that a
// loop run at every step neither allocates nor clears it each time (one per type T).
template <class T> std::vector<T>& thread_scratch(std::size_t n) {
    thread_local std::vector<T> buffer;
    if (buffer.size() < n)
        buffer.resize(n);
    return buffer;
}

// Accepts every particle (the serial loops).
struct AllParticles {
    bool operator()(std::size_t) const { return true; }
};

// The particles [lo, hi) of one task of a parallel scatter.
struct ParticleRange {
    std::size_t lo = 0, hi = 0;
    bool operator()(std::size_t p) const { return p - lo < hi - lo; }
};

// Calls add(k, range) for every pair k, in pair-list order, that has a particle in the
// range of task `part` of `parts` (particles cut into contiguous ranges). Each particle's
// sums are thus made by one task, adding the pairs' terms in the order of the serial loop.
template <class Add>
inline void scatter_pairs(std::size_t part, std::size_t parts, std::size_t n, const int32_t* pi,
                          const int32_t* pj, std::size_t npairs, Add&& add) {
    const ParticleRange range{part_begin(n, parts, part), part_begin(n, parts, part + 1)};
    for (std::size_t k = 0; k < npairs; ++k)
        if (range(static_cast<std::size_t>(pi[k])) || range(static_cast<std::size_t>(pj[k])))
            add(k, range);
}

// The contact and the lubrication parts of one pair's totals (PairResult or FastPairResult).
template <class Result>
inline void add_contact_totals(const Result& res, const Vec3& r_ij, ForceTotals& t) {
    ++t.n_contacts;
    t.overlap_sum += res.overlap;
    t.overlap_max = std::max(t.overlap_max, res.overlap);
    add_outer(t.virial_contact, r_ij, res.force_contact_i);
}
template <class Result>
inline void add_hydro_totals(const Result& res, const Vec3& r_ij, ForceTotals& t) {
    ++t.n_lubricated;
    add_outer(t.virial_hydro, r_ij, res.force_hydro_i);
}

// One pair's forces and torques on those of i and j that `owns` accepts.
template <class Result, class Owns>
inline void add_pair_forces(const Result& res, std::size_t i, std::size_t j, double* force_hydro,
                            double* force_contact, double* torque, const Owns& owns) {
    if (res.in_contact) {
        if (owns(i))
            add_to(force_contact, i, res.force_contact_i);
        if (owns(j))
            add_to(force_contact, j, -res.force_contact_i);
    }
    if (res.lubricated) {
        if (owns(i))
            add_to(force_hydro, i, res.force_hydro_i);
        if (owns(j))
            add_to(force_hydro, j, -res.force_hydro_i);
        if (owns(i))
            add_to(torque, i, res.torque_i);
        if (owns(j))
            add_to(torque, j, res.torque_j);
    }
}

// Adds one pair's forces, torques, virials and counts (PairResult or FastPairResult).
template <class Result>
inline void accumulate_pair(const Result& res, std::size_t i, std::size_t j, const Vec3& r_ij,
                            ForceTotals& t, double* force_hydro, double* force_contact,
                            double* torque) {
    if (res.in_contact)
        add_contact_totals(res, r_ij, t);
    if (res.lubricated)
        add_hydro_totals(res, r_ij, t);
    add_pair_forces(res, i, j, force_hydro, force_contact, torque, AllParticles{});
}

// Number of particles the pair list refers to (largest index + 1).
inline std::size_t n_particles_of(const int32_t* pi, const int32_t* pj, std::size_t npairs) {
    int32_t m = -1;
    for (std::size_t k = 0; k < npairs; ++k)
        m = std::max(m, std::max(pi[k], pj[k]));
    return static_cast<std::size_t>(m + 1);
}

// What a force loop reads per pair.
struct PairInputs {
    const double *pos, *vel, *omega, *radius;
    const Box* box;
    const int32_t *pi, *pj;
    const LubricationParams* lub;
    const ContactParams* con;
    const PairTypeTable* table; // species constants (used by the fast kernel only)
};

// Pair k of a force loop: its minimum-image separation r_ij and its result, from the fast
// kernel (kFast: the species table applies) or the core's pair_interaction; kLub: with
// lubrication. Each copy has a coefficient cache of its own (one per block of pairs).
template <bool kFast, bool kLub> struct PairEval {
    static constexpr bool fast = kFast;
    PairInputs in;
    CoefficientCache cache{};
    int crossings = 0; // Lees-Edwards images crossed by the last pair's separation

    explicit PairEval(const PairInputs& inputs) : in(inputs) {}

    void operator()(std::size_t k, FastPairResult& res, Vec3& r_ij) {
        const std::size_t i = in.pi[k], j = in.pj[k];
        r_ij = load(in.pos, i) - load(in.pos, j);
        crossings = in.box->minimum_image(r_ij);
        Vec3 v_j = load(in.vel, j);
        // j's image at y_j + crossings * Ly moves with the flow there
        v_j.x += static_cast<double>(crossings) * in.box->velocity_jump;
        if constexpr (kFast) {
            fast_pair<kLub>(r_ij, in.table->get(i, j), load(in.vel, i), v_j, load(in.omega, i),
                            load(in.omega, j), *in.lub, *in.con, res);
        } else {
            const PairResult p = pair_interaction(r_ij, in.radius[i], in.radius[j], load(in.vel, i),
                                                  v_j, load(in.omega, i), load(in.omega, j),
                                                  *in.lub, *in.con, kLub, &cache);
            res.lubricated = p.lubricated;
            res.in_contact = p.in_contact;
            res.overlap = p.overlap;
            res.force_hydro_i = p.force_hydro_i;
            res.force_contact_i = p.force_contact_i;
            res.torque_i = p.torque_i;
            res.torque_j = p.torque_j;
            res.squeeze = p.squeeze;
            res.normal = p.normal;
        }
    }
};

// Calls body(eval) with the PairEval that applies: the fast kernel where the species
// table is usable, else the core's (polydisperse systems).
template <class Body>
inline auto with_pair_eval(const PairInputs& in, bool fast, bool with_lubrication, Body&& body) {
    if (fast)
        return with_lubrication ? body(PairEval<true, true>(in)) : body(PairEval<true, false>(in));
    return with_lubrication ? body(PairEval<false, true>(in)) : body(PairEval<false, false>(in));
}

// The pair loop of compute_pair_forces. With threads: the pairs' results in blocks (any
// thread), then each particle's sums by one task and each total by one task, both in
// pair-list order, so that the result is bitwise that of the serial loop.
template <class Eval>
inline ForceTotals pair_force_loop(Eval eval, const int32_t* pi, const int32_t* pj,
                                   std::size_t npairs, std::size_t n, int threads,
                                   double* force_hydro, double* force_contact, double* torque) {
    ForceTotals t;
    if (parallel_blocks(npairs, threads, kPairGrain) == 1) {
        FastPairResult res;
        Vec3 r_ij;
        for (std::size_t k = 0; k < npairs; ++k) {
            eval(k, res, r_ij);
            accumulate_pair(res, pi[k], pj[k], r_ij, t, force_hydro, force_contact, torque);
        }
        return t;
    }
    struct Record {
        FastPairResult res;
        Vec3 r_ij;
    };
    std::vector<Record>& rec = thread_scratch<Record>(npairs);
    parallel_for(npairs, threads, kPairGrain, [&](std::size_t begin, std::size_t end) {
        Eval local = eval;
        for (std::size_t k = begin; k < end; ++k)
            local(k, rec[k].res, rec[k].r_ij);
    });
    const std::size_t parts = static_cast<std::size_t>(threads);
    parallel_tasks(parts + 2, threads, [&](std::size_t task) {
        if (task == parts) {
            for (std::size_t k = 0; k < npairs; ++k)
                if (rec[k].res.in_contact)
                    add_contact_totals(rec[k].res, rec[k].r_ij, t);
        } else if (task == parts + 1) {
            for (std::size_t k = 0; k < npairs; ++k)
                if (rec[k].res.lubricated)
                    add_hydro_totals(rec[k].res, rec[k].r_ij, t);
        } else {
            scatter_pairs(task, parts, n, pi, pj, npairs,
                          [&](std::size_t k, const ParticleRange& own) {
                              add_pair_forces(rec[k].res, pi[k], pj[k], force_hydro, force_contact,
                                              torque, own);
                          });
        }
    });
    return t;
}

// Accumulates into force_hydro, force_contact, torque (each 3N, zeroed by the caller).
// n_particles: the length of radius (0: the largest index in the pair list + 1).
// threads: at most this many threads; the result does not depend on it.
inline ForceTotals compute_pair_forces(const double* pos, const double* vel, const double* omega,
                                       const double* radius, const Box& box, const int32_t* pi,
                                       const int32_t* pj, std::size_t npairs,
                                       const LubricationParams& lub, const ContactParams& con,
                                       bool with_lubrication, double* force_hydro,
                                       double* force_contact, double* torque,
                                       std::size_t n_particles = 0, int threads = 1) {
    if (n_particles == 0)
        n_particles = n_particles_of(pi, pj, npairs);
    const PairTypeTable table(radius, n_particles, lub, with_lubrication);
    const PairInputs in{pos, vel, omega, radius, &box, pi, pj, &lub, &con, &table};
    return with_pair_eval(in, table.usable(), with_lubrication, [&](auto eval) {
        return pair_force_loop(eval, pi, pj, npairs, n_particles, threads, force_hydro,
                               force_contact, torque);
    });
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

// Block rows per block of the parallel loops over the matrix's rows.
constexpr std::size_t kRowGrain = 64;

// Assembled in three passes that give the same matrix for any number of threads (and the
// same as a serial loop over the pairs): the pairs' geometry and resistance functions
// (parallel over pairs); the pairs of each block row, in pair order (serial, a counting
// sort); each block row's sums and entries (parallel over rows).
inline CSRMatrix assemble_resistance(const double* pos, const double* radius, const Box& box,
                                     const int32_t* pi, const int32_t* pj, std::size_t npairs,
                                     const LubricationParams& lub, const int32_t* mobile_index,
                                     std::size_t n_particles, double self_drag, int threads = 1,
                                     std::vector<SqueezeCoupling>* couplings = nullptr) {
    int32_t n_mobile = 0;
    for (std::size_t k = 0; k < n_particles; ++k)
        n_mobile = std::max(n_mobile, mobile_index[k] + 1);
    const std::size_t rows = static_cast<std::size_t>(n_mobile);

    // 1. Lubricated pairs: their geometry and the functions their blocks are built from.
    struct PairRecord {
        bool active;
        PairGeometry g;
        PairBlocks b;
    };
    std::vector<PairRecord>& rec = thread_scratch<PairRecord>(npairs);
    parallel_for(npairs, threads, kPairGrain, [&](std::size_t begin, std::size_t end) {
        for (std::size_t k = begin; k < end; ++k) {
            PairRecord& p = rec[k];
            p.active = false;
            const std::size_t i = pi[k], j = pj[k];
            if (mobile_index[i] < 0 && mobile_index[j] < 0)
                continue;
            Vec3 r_ij = load(pos, i) - load(pos, j);
            box.minimum_image(r_ij);
            p.g = lubrication_geometry(r_ij, radius[i], radius[j], lub);
            if (!p.g.active)
                continue;
            p.active = true;
            p.b = pair_blocks(p.g, pair_resistance(lub, radius[i], radius[j], p.g.h_eff));
        }
    });

    // the squeeze couplings between mobile particles (the squeeze network preconditioner's,
    // squeeze_network.hpp), in pair order
    if (couplings) {
        couplings->clear();
        for (std::size_t k = 0; k < npairs; ++k) {
            const int32_t bi = mobile_index[pi[k]], bj = mobile_index[pj[k]];
            if (rec[k].active && bi >= 0 && bj >= 0)
                couplings->push_back(
                    {bi, bj, std::sqrt(lub.viscosity * rec[k].b.squeeze) * rec[k].g.n});
        }
    }

    // 2. The lubricated pairs of each block row in pair order: 2k for the row of i (blocks
    // ii and ij), 2k + 1 for the row of j (jj and ji).
    std::vector<int32_t> row_start(rows + 1, 0);
    for (std::size_t k = 0; k < npairs; ++k)
        if (rec[k].active)
            for (const int32_t b : {mobile_index[pi[k]], mobile_index[pj[k]]})
                if (b >= 0)
                    ++row_start[b + 1];
    for (std::size_t r = 0; r < rows; ++r)
        row_start[r + 1] += row_start[r];
    std::vector<int64_t> items(static_cast<std::size_t>(row_start[rows]));
    {
        std::vector<int32_t> fill(row_start.begin(), row_start.end() - 1);
        for (std::size_t k = 0; k < npairs; ++k) {
            if (!rec[k].active)
                continue;
            const int32_t bi = mobile_index[pi[k]], bj = mobile_index[pj[k]];
            if (bi >= 0)
                items[fill[bi]++] = 2 * static_cast<int64_t>(k);
            if (bj >= 0)
                items[fill[bj]++] = 2 * static_cast<int64_t>(k) + 1;
        }
    }
    std::vector<int32_t> row_particle(rows, -1);
    for (std::size_t k = 0; k < n_particles; ++k)
        if (mobile_index[k] >= 0)
            row_particle[mobile_index[k]] = static_cast<int32_t>(k);
    // the block column that item q of a row couples to (-1: a prescribed particle)
    auto column_of = [&](int64_t q) {
        const std::size_t k = static_cast<std::size_t>(q / 2);
        return (q % 2 == 0) ? mobile_index[pj[k]] : mobile_index[pi[k]];
    };

    // 3a. Distinct block columns per block row (the diagonal and the coupled particles;
    // a pair met twice through periodic images couples the same two blocks twice).
    std::vector<int64_t> row_blocks(rows + 1, 0);
    parallel_for(rows, threads, kRowGrain, [&](std::size_t begin, std::size_t end) {
        std::vector<int32_t> cols;
        for (std::size_t r = begin; r < end; ++r) {
            cols.assign(1, static_cast<int32_t>(r));
            for (int32_t q = row_start[r]; q < row_start[r + 1]; ++q)
                if (column_of(items[q]) >= 0)
                    cols.push_back(column_of(items[q]));
            std::sort(cols.begin(), cols.end());
            row_blocks[r + 1] = std::unique(cols.begin(), cols.end()) - cols.begin();
        }
    });
    for (std::size_t r = 0; r < rows; ++r)
        row_blocks[r + 1] += row_blocks[r];

    CSRMatrix m;
    m.n = 6 * static_cast<int64_t>(n_mobile);
    m.indptr.assign(static_cast<std::size_t>(m.n) + 1, 0);
    m.indices.resize(static_cast<std::size_t>(36 * row_blocks[rows]));
    m.data.resize(m.indices.size());

    // 3b. Per block row: the diagonal block (the pairs' terms in pair order, then the
    // isolated-sphere drag), the off-diagonal blocks sorted by column with those of the
    // same column summed in that order, and the six scalar rows.
    parallel_for(rows, threads, kRowGrain, [&](std::size_t begin, std::size_t end) {
        std::vector<double> blocks;                        // 36 per block: the diagonal first
        std::vector<std::pair<int32_t, std::size_t>> cols; // (column, block)
        double self[36], other[36];
        for (std::size_t r = begin; r < end; ++r) {
            blocks.assign(36, 0.0);
            cols.assign(1, {static_cast<int32_t>(r), 0});
            for (int32_t q = row_start[r]; q < row_start[r + 1]; ++q) {
                const int64_t item = items[q];
                const PairRecord& p = rec[static_cast<std::size_t>(item / 2)];
                const int32_t col = column_of(item);
                double* off = col >= 0 ? other : nullptr;
                if (item % 2 == 0)
                    pair_resistance_blocks(p.g, p.b, lub.viscosity, self, off, nullptr, nullptr);
                else
                    pair_resistance_blocks(p.g, p.b, lub.viscosity, nullptr, nullptr, off, self);
                for (int e = 0; e < 36; ++e)
                    blocks[e] += self[e];
                if (col >= 0) {
                    cols.emplace_back(col, blocks.size() / 36);
                    blocks.insert(blocks.end(), other, other + 36);
                }
            }
            if (row_particle[r] >= 0) {
                const double a = radius[row_particle[r]];
                for (int d = 0; d < 3; ++d) {
                    blocks[7 * d] += self_drag * 6.0 * kPi * lub.viscosity * a;
                    blocks[7 * (d + 3)] += self_drag * 8.0 * kPi * lub.viscosity * a * a * a;
                }
            }
            std::sort(cols.begin(), cols.end(),
                      [](const auto& x, const auto& y) { return x.first < y.first; });
            // merge the blocks of one column into the first of them
            std::size_t nb = 0;
            for (std::size_t c = 0; c < cols.size(); ++c) {
                if (nb > 0 && cols[nb - 1].first == cols[c].first) {
                    double* into = &blocks[36 * cols[nb - 1].second];
                    const double* add = &blocks[36 * cols[c].second];
                    for (int e = 0; e < 36; ++e)
                        into[e] += add[e];
                } else {
                    cols[nb++] = cols[c];
                }
            }
            const std::size_t base = static_cast<std::size_t>(36 * row_blocks[r]);
            for (int d = 0; d < 6; ++d) {
                std::size_t at = base + static_cast<std::size_t>(d) * 6 * nb;
                for (std::size_t c = 0; c < nb; ++c) {
                    const double* blk = &blocks[36 * cols[c].second];
                    for (int e = 0; e < 6; ++e, ++at) {
                        m.indices[at] = 6 * cols[c].first + e;
                        m.data[at] = blk[6 * d + e];
                    }
                }
                m.indptr[6 * r + d + 1] = static_cast<int32_t>(at);
            }
        }
    });
    return m;
}

} // namespace confsusp
