// Velocity-Verlet steps of the embedded engine's inertial integrator, run in C++ so that
// a step costs one pass over the pairs. Same scheme as ShearCell._verlet_step in Python
// (which remains the reference and handles smooth walls): half kick with F(n), drift,
// walls and Lees-Edwards images moved to t + dt, forces evaluated with the half-step
// velocities, second half kick. The caller rebuilds the pair lists between calls; a call
// stops early when particles or walls have used up half the neighbour skin.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "box.hpp"
#include "core/implicit_lubrication.hpp"
#include "core/implicit_squeeze.hpp"
#include "core/pair_kernel.hpp"
#include "core/pair_physics.hpp"
#include "forces.hpp"
#include "lattice_wall.hpp"

namespace confsusp {

// Imposed strain gamma(t): oscillatory gamma0 sin(omega t) or steady t.
struct Protocol {
    bool oscillatory = true;
    double gamma0 = 1.0, omega = 1.0;
    double strain(double t) const { return oscillatory ? gamma0 * std::sin(omega * t) : t; }
    double rate(double t) const { return oscillatory ? gamma0 * omega * std::cos(omega * t) : 1.0; }
};

struct VerletSystem {
    std::size_t n = 0, m = 0;
    double *pos, *vel, *omg, *force, *torque; // suspension state and F(n), T(n) (in/out)
    const double *radius, *inv_mass, *inv_inertia, *drag_t, *drag_r;
    const double* partner_pos0; // wall particles at the start of the call
    const double* partner_radius;
    const int32_t* partner_side; // 0: bottom wall, 1: top wall
    const int32_t *ss_i, *ss_j, *sp_i, *sp_k;
    std::size_t n_ss = 0, n_sp = 0;
    LubricationParams lub, wall_lub;
    bool lubricate = true, lubricate_walls = false;
    ContactParams con;
    Box box; // kind and lengths; offsets follow the protocol
    bool bulk = true;
    bool both_walls_move = false;
    // the squeeze damping backward-Euler in each half kick (core/implicit_squeeze.hpp)
    // instead of in the explicit pair forces; lub.squeeze_in_force must then be false
    bool implicit_squeeze = false;
    // every lubrication mode backward-Euler in each half kick (core/implicit_lubrication.hpp),
    // the explicit forces then contacts and drag only; lub.lubrication_in_force and
    // wall_lub.lubrication_in_force must be false (implicit_squeeze is then unused)
    bool implicit_lubrication = false;
    double squeeze_rtol = 1e-6; // relative residual of the implicit kicks' conjugate gradients
    // both walls as lattices (the sp_* candidate lists are then empty and unused)
    bool lattice_walls = false;
    LatticeWall lattice[2];
    double H = 1.0;            // gap between the wall surfaces
    double y0 = 0.0, y1 = 1.0; // the surfaces
    Protocol protocol;
};

struct WallState {
    double disp[2], vel[2];
};

inline WallState walls_at(const VerletSystem& s, double t) {
    const double u = s.protocol.strain(t) * s.H, v = s.protocol.rate(t) * s.H;
    WallState w;
    if (s.both_walls_move) {
        w.disp[0] = -0.5 * u, w.disp[1] = 0.5 * u, w.vel[0] = -0.5 * v, w.vel[1] = 0.5 * v;
    } else {
        w.disp[0] = 0.0, w.disp[1] = u, w.vel[0] = 0.0, w.vel[1] = v;
    }
    return w;
}

inline Box box_at(const VerletSystem& s, double t) {
    Box b = s.box;
    if (b.kind == BoxKind::LeesEdwards) {
        const double off = s.protocol.strain(t) * b.L[1];
        b.x_offset = off - b.L[0] * std::floor(off / b.L[0] + 0.5);
        b.velocity_jump = s.protocol.rate(t) * b.L[1];
    }
    return b;
}

// What one pair adds in verlet_forces: f to the first sphere and -f to the second (a wall
// particle is not integrated), t_i and t_j to their torques; has_force / has_torque say
// whether it adds anything (the fast kernel's pairs beyond reach add nothing).
struct VerletTerm {
    bool has_force = false, has_torque = false;
    Vec3 f, t_i, t_j;
    bool lubricated = false; // the squeeze's coefficient, normal and frame velocity
    double squeeze = 0.0, u = 0.0;
    Vec3 n;
    // for the implicit lubrication: the resistances (times eta_f), the levers, and the
    // partner frame's velocity (a wall particle's; a Lees-Edwards image's offset)
    PairResistance resistance;
    double lever_i = 0.0, lever_j = 0.0;
    Vec3 frame;
};

// Where verlet_forces collects the lubricated pairs for an implicit kick (null: not).
struct ImplicitTerms {
    std::vector<SqueezeTerm>* squeeze = nullptr;
    std::vector<LubricationTerm>* lubrication = nullptr;
    bool any() const { return squeeze || lubrication; }
    void clear() const {
        if (squeeze)
            squeeze->clear();
        if (lubrication)
            lubrication->clear();
    }
    // the term of a lubricated pair (j < 0: a wall particle)
    void add(const VerletTerm& term, std::size_t i, long j) const {
        if (!term.lubricated)
            return;
        if (squeeze) {
            SqueezeTerm t;
            t.i = static_cast<int32_t>(i);
            t.j = static_cast<int32_t>(j);
            t.n = term.n;
            t.c = term.squeeze;
            t.u = term.u;
            squeeze->push_back(t);
        }
        if (lubrication) {
            LubricationTerm t;
            t.i = static_cast<int32_t>(i);
            t.j = static_cast<int32_t>(j);
            t.g.active = true;
            t.g.n = term.n;
            t.g.lever_i = term.lever_i;
            t.g.lever_j = term.lever_j;
            t.R = term.resistance;
            t.u = term.frame;
            lubrication->push_back(t);
        }
    }
};

// The term of a sphere pair from its result, with the arithmetic of the core's
// f = hydro + contact (contact and hydro are zero where their flags are not set).
template <bool kFast> inline void verlet_term(const FastPairResult& res, VerletTerm& out) {
    out.lubricated = res.lubricated;
    if (res.lubricated) {
        out.squeeze = res.squeeze;
        out.n = res.normal;
        out.resistance = res.resistance;
        out.lever_i = res.lever_i;
        out.lever_j = res.lever_j;
        out.frame = Vec3{};
    }
    if constexpr (kFast) {
        out.has_force = res.lubricated || res.in_contact;
        out.has_torque = res.lubricated;
        if (res.lubricated) {
            out.f = res.in_contact ? res.force_hydro_i + res.force_contact_i
                                   : res.force_hydro_i + Vec3{};
            out.t_i = res.torque_i;
            out.t_j = res.torque_j;
        } else if (res.in_contact) {
            out.f = Vec3{} + res.force_contact_i;
        }
    } else {
        // the core's result: every field is set (zero outside its flag)
        out.has_force = out.has_torque = true;
        out.f = res.force_hydro_i + res.force_contact_i;
        out.t_i = res.torque_i;
        out.t_j = res.torque_j;
    }
}

// Adds a term to the spheres among i and j (j < 0: a wall particle) that `owns` accepts.
template <class Owns>
inline void add_verlet_term(const VerletTerm& term, std::size_t i, long j, double* force,
                            double* torque, const Owns& owns) {
    if (term.has_force) {
        if (owns(i))
            add_to(force, i, term.f);
        if (j >= 0 && owns(static_cast<std::size_t>(j)))
            add_to(force, static_cast<std::size_t>(j), -term.f);
    }
    if (term.has_torque) {
        if (owns(i))
            add_to(torque, i, term.t_i);
        if (j >= 0 && owns(static_cast<std::size_t>(j)))
            add_to(torque, static_cast<std::size_t>(j), term.t_j);
    }
}

// Total force and torque on every sphere for velocities (vel, omg) at time t. `table`
// (species constants of the suspension radii, or null) selects the fast pair kernel.
// threads: at most this many threads; the result does not depend on it (the pairs' terms
// in blocks on any thread, then each sphere's sums by one task in the serial order: its
// sphere pairs, its wall pairs, then its drag).
inline void verlet_forces(const VerletSystem& s, const double* vel, const double* omg, double t,
                          double t0, double* force, double* torque,
                          const PairTypeTable* table = nullptr, int threads = 1,
                          const ImplicitTerms& implicit = {}) {
    const Box box = box_at(s, t);
    const WallState w = walls_at(s, t), w0 = walls_at(s, t0);
    const double rate = s.protocol.rate(t);
    // contact plus (where walls lubricate) the lubrication range of a sphere-wall pair
    auto wall_reach = [&](double a_i, double a_p) {
        double reach = a_i + a_p;
        if (s.lubricate_walls)
            reach +=
                std::max(0.0, s.wall_lub.h_max * gap_scale_length(s.wall_lub.gap_scale, a_i, a_p));
        return reach;
    };
    // the term of a sphere with a wall particle moving at vp (its pair function's result)
    auto wall_verlet_term = [](const PairResult& res, const Vec3& vp, VerletTerm& out) {
        out.has_force = out.has_torque = true;
        out.f = res.force_hydro_i + res.force_contact_i;
        out.t_i = res.torque_i;
        out.lubricated = res.lubricated;
        if (res.lubricated) {
            out.squeeze = res.squeeze;
            out.n = res.normal;
            out.u = res.normal.x * vp.x; // the wall particle's approach
            out.resistance = res.resistance;
            out.lever_i = res.lever_i;
            out.lever_j = res.lever_j;
            out.frame = vp;
        }
    };
    // the term of wall pair k (sphere sp_i[k] and wall particle sp_k[k])
    auto wall_term = [&](std::size_t k, CoefficientCache& cache, VerletTerm& out) {
        const std::size_t i = s.sp_i[k], p = s.sp_k[k];
        const int side = s.partner_side[p];
        Vec3 xp = load(s.partner_pos0, p);
        xp.x += w.disp[side] - w0.disp[side];
        Vec3 r_ip = load(s.pos, i) - xp;
        box.minimum_image(r_ip);
        // most candidates of a fine wall lattice are beyond reach (at the seed's 0.1a wall
        // particles, 99 %): leave them before the pair function (its exact test decides
        // the rest; the margin only keeps that test the judge at the boundary)
        const double a_i = s.radius[i], a_p = s.partner_radius[p];
        const double reach = wall_reach(a_i, a_p);
        if (dot(r_ip, r_ip) > reach * reach * (1.0 + 1e-9)) {
            out = VerletTerm{};
            return;
        }
        const Vec3 vp{w.vel[side], 0.0, 0.0};
        const PairResult res =
            pair_interaction(r_ip, a_i, a_p, load(vel, i), vp, load(omg, i), Vec3{}, s.wall_lub,
                             s.con, s.lubricate_walls, &cache);
        wall_verlet_term(res, vp, out);
    };
    // the terms of sphere i with the particles of both lattice walls, in wall, row and
    // column order (visit(term) for each; the same physics as wall_term)
    auto lattice_terms = [&](std::size_t i, CoefficientCache& cache, auto&& visit) {
        const Vec3 x_i = load(s.pos, i), v_i = load(vel, i), w_i = load(omg, i);
        const double a_i = s.radius[i];
        for (int side = 0; side < 2; ++side) {
            const LatticeWall& wall = s.lattice[side];
            const Vec3 vp{w.vel[side], 0.0, 0.0};
            visit_lattice_partners(
                wall, w.disp[side], box, x_i, wall_reach(a_i, wall.radius) * (1.0 + 1e-9),
                [&](const Vec3& r_ip, double a_p) {
                    const PairResult res =
                        pair_interaction(r_ip, a_i, a_p, v_i, vp, w_i, Vec3{}, s.wall_lub, s.con,
                                         s.lubricate_walls, &cache);
                    if (!res.lubricated && !res.in_contact)
                        return;
                    VerletTerm term;
                    wall_verlet_term(res, vp, term);
                    visit(term);
                });
        }
    };
    // a sphere pair's frame velocity: j's image moves with the flow at its image
    auto image_rate = [&](int crossings, VerletTerm& term) {
        if (term.lubricated) {
            term.u = term.n.x * static_cast<double>(crossings) * box.velocity_jump;
            term.frame = Vec3{static_cast<double>(crossings) * box.velocity_jump, 0.0, 0.0};
        }
    };
    implicit.clear();
    // isolated-sphere drag relative to the imposed flow
    auto drag = [&](std::size_t i) {
        const double y = s.pos[3 * i + 1];
        const double u_inf =
            s.bulk ? rate * y : w.vel[0] + (y - s.y0) / (s.y1 - s.y0) * (w.vel[1] - w.vel[0]);
        force[3 * i] -= s.drag_t[i] * (vel[3 * i] - u_inf);
        force[3 * i + 1] -= s.drag_t[i] * vel[3 * i + 1];
        force[3 * i + 2] -= s.drag_t[i] * vel[3 * i + 2];
        torque[3 * i] -= s.drag_r[i] * omg[3 * i];
        torque[3 * i + 1] -= s.drag_r[i] * omg[3 * i + 1];
        torque[3 * i + 2] -= s.drag_r[i] * (omg[3 * i + 2] + 0.5 * rate);
    };
    const PairInputs in{s.pos, vel, omg, s.radius, &box, s.ss_i, s.ss_j, &s.lub, &s.con, table};
    const std::size_t n_terms = s.n_ss + s.n_sp;
    with_pair_eval(in, table && table->usable(), s.lubricate, [&](auto eval) {
        constexpr bool kFast = decltype(eval)::fast;
        if (parallel_blocks(n_terms, threads, kPairGrain) == 1) {
            std::fill(force, force + 3 * s.n, 0.0);
            std::fill(torque, torque + 3 * s.n, 0.0);
            FastPairResult res;
            Vec3 r_ij;
            VerletTerm term;
            for (std::size_t k = 0; k < s.n_ss; ++k) {
                eval(k, res, r_ij);
                verlet_term<kFast>(res, term);
                add_verlet_term(term, s.ss_i[k], s.ss_j[k], force, torque, AllParticles{});
                if (implicit.any()) {
                    image_rate(eval.crossings, term);
                    implicit.add(term, s.ss_i[k], s.ss_j[k]);
                }
            }
            for (std::size_t k = 0; k < s.n_sp; ++k) {
                wall_term(k, eval.cache, term);
                add_verlet_term(term, s.sp_i[k], -1, force, torque, AllParticles{});
                implicit.add(term, s.sp_i[k], -1);
            }
            if (s.lattice_walls)
                for (std::size_t i = 0; i < s.n; ++i)
                    lattice_terms(i, eval.cache, [&](const VerletTerm& t) {
                        add_verlet_term(t, i, -1, force, torque, AllParticles{});
                        implicit.add(t, i, -1);
                    });
            for (std::size_t i = 0; i < s.n; ++i)
                drag(i);
            return;
        }
        std::vector<VerletTerm>& terms = thread_scratch<VerletTerm>(n_terms);
        parallel_for(n_terms, threads, kPairGrain, [&](std::size_t begin, std::size_t end) {
            auto local = eval;
            FastPairResult res;
            Vec3 r_ij;
            for (std::size_t k = begin; k < end; ++k) {
                if (k < s.n_ss) {
                    local(k, res, r_ij);
                    verlet_term<kFast>(res, terms[k]);
                    image_rate(local.crossings, terms[k]);
                } else {
                    wall_term(k - s.n_ss, local.cache, terms[k]);
                }
            }
        });
        if (implicit.any()) // in term order, as the serial loop
            for (std::size_t k = 0; k < n_terms; ++k)
                implicit.add(terms[k], k < s.n_ss ? s.ss_i[k] : s.sp_i[k - s.n_ss],
                             k < s.n_ss ? static_cast<long>(s.ss_j[k]) : -1L);
        const std::size_t parts = static_cast<std::size_t>(threads);
        // the lattice walls' implicit terms of each part, appended in part (= sphere) order
        const std::size_t lattice_parts = implicit.any() && s.lattice_walls ? parts : 0;
        std::vector<std::vector<SqueezeTerm>> lattice_squeeze(lattice_parts);
        std::vector<std::vector<LubricationTerm>> lattice_lubrication(lattice_parts);
        parallel_tasks(parts, threads, [&](std::size_t part) {
            const ParticleRange own{part_begin(s.n, parts, part), part_begin(s.n, parts, part + 1)};
            std::fill(force + 3 * own.lo, force + 3 * own.hi, 0.0);
            std::fill(torque + 3 * own.lo, torque + 3 * own.hi, 0.0);
            scatter_pairs(part, parts, s.n, s.ss_i, s.ss_j, s.n_ss,
                          [&](std::size_t k, const ParticleRange& range) {
                              add_verlet_term(terms[k], s.ss_i[k], s.ss_j[k], force, torque, range);
                          });
            for (std::size_t k = 0; k < s.n_sp; ++k)
                if (own(s.sp_i[k]))
                    add_verlet_term(terms[s.n_ss + k], s.sp_i[k], -1, force, torque, own);
            if (s.lattice_walls) {
                CoefficientCache cache;
                for (std::size_t i = own.lo; i < own.hi; ++i)
                    lattice_terms(i, cache, [&](const VerletTerm& t) {
                        add_verlet_term(t, i, -1, force, torque, own);
                        if (lattice_parts)
                            ImplicitTerms{implicit.squeeze ? &lattice_squeeze[part] : nullptr,
                                          implicit.lubrication ? &lattice_lubrication[part]
                                                               : nullptr}
                                .add(t, i, -1);
                    });
            }
            for (std::size_t i = own.lo; i < own.hi; ++i)
                drag(i);
        });
        for (std::size_t part = 0; part < lattice_parts; ++part) {
            if (implicit.squeeze)
                implicit.squeeze->insert(implicit.squeeze->end(), lattice_squeeze[part].begin(),
                                         lattice_squeeze[part].end());
            if (implicit.lubrication)
                implicit.lubrication->insert(implicit.lubrication->end(),
                                             lattice_lubrication[part].begin(),
                                             lattice_lubrication[part].end());
        }
    });
}

// What a call of verlet_run did.
struct VerletRunStats {
    long steps = 0;
    long squeeze_iterations = 0; // conjugate-gradient iterations of the implicit kicks
    int squeeze_max_iterations = 0;
};

// Books a kick's iterations; throws if its solve failed.
inline void count_implicit_kick(const ConjugateGradientResult& r, const char* what,
                                VerletRunStats& stats) {
    if (!r.converged)
        throw std::runtime_error(std::string(what) + ": conjugate gradients did not converge (" +
                                 std::to_string(r.iterations) + " iterations, residual " +
                                 std::to_string(r.residual) + "); lower integrator.safety");
    stats.squeeze_iterations += r.iterations;
    stats.squeeze_max_iterations = std::max(stats.squeeze_max_iterations, r.iterations);
}

// Backward-Euler squeeze over a kick of length tau (throws if the solve fails).
// correction: the previous kick's v' - v (the first guess), replaced by this one's.
inline void implicit_squeeze_kick(const VerletSystem& s, const std::vector<SqueezeTerm>& terms,
                                  double tau, double* vel, std::vector<double>& correction,
                                  VerletRunStats& stats) {
    const SqueezeSolveResult r = solve_implicit_squeeze(terms, s.inv_mass, s.n, tau, vel,
                                                        s.squeeze_rtol, 1000, correction.data());
    count_implicit_kick(r, "implicit squeeze", stats);
}

// Backward-Euler lubrication (every mode) over a kick, on vel and omg, with the operator
// of the current positions. correction: the previous kick's U' - U (6 per sphere),
// replaced by this one's.
inline void implicit_lubrication_kick(const VerletSystem& s, const ImplicitLubrication& op,
                                      double* vel, double* omg, std::vector<double>& correction,
                                      VerletRunStats& stats) {
    const LubricationSolveResult r = op.solve(vel, omg, s.squeeze_rtol, 2000, correction.data());
    count_implicit_kick(r, "implicit lubrication", stats);
}

// Up to n_steps steps of size dt from time t0. threads: for the force loop (the result
// does not depend on it). Explicit squeeze: s.force, s.torque hold F(n) on entry (the
// caller's). Implicit squeeze: they are evaluated here at the entry state (so a call
// depends on the state alone and a resumed run repeats an uninterrupted one; where the
// caller splits the steps into calls, at samples and neighbour rebuilds, changes the
// trajectory at O(dt), as F(n) then uses v(n) instead of v(n - 1/2)), then each
// half kick is followed by the backward-Euler squeeze over dt/2 at the positions of
// that kick (x(n) for the first, x(n+1) for the second), so that the step reduces to
// velocity Verlet where dt is small against the pair damping times.
inline VerletRunStats verlet_run(VerletSystem& s, double t0, double dt, long n_steps, double skin,
                                 int threads = 1) {
    std::vector<double> v_half(3 * s.n), w_half(3 * s.n), moved(3 * s.n, 0.0);
    const Box box0 = box_at(s, t0);
    const WallState wall0 = walls_at(s, t0);
    const PairTypeTable table(s.radius, s.n, s.lub, s.lubricate);
    VerletRunStats stats;
    // the implicit kicks' terms, of the current positions
    std::vector<SqueezeTerm> squeeze;
    std::vector<LubricationTerm> lubrication;
    ImplicitTerms implicit;
    if (s.implicit_lubrication)
        implicit.lubrication = &lubrication;
    else if (s.implicit_squeeze)
        implicit.squeeze = &squeeze;
    std::vector<double> correction(s.implicit_lubrication ? 6 * s.n : 3 * s.n, 0.0);
    ImplicitLubrication lubrication_op; // of the current positions: serves two kicks
    // the forces at positions (and the implicit lubrication's operator there)
    auto forces = [&](const double* vel, const double* omg, double t) {
        verlet_forces(s, vel, omg, t, t0, s.force, s.torque, &table, threads, implicit);
        if (implicit.lubrication)
            lubrication_op.prepare(lubrication, s.inv_mass, s.inv_inertia, s.n, 0.5 * dt);
    };
    // the kick after each half kick of velocity Verlet (none where all is explicit)
    auto implicit_kick = [&](double* vel, double* omg) {
        if (implicit.lubrication)
            implicit_lubrication_kick(s, lubrication_op, vel, omg, correction, stats);
        else if (implicit.squeeze)
            implicit_squeeze_kick(s, squeeze, 0.5 * dt, vel, correction, stats);
    };
    if (implicit.any())
        forces(s.vel, s.omg, t0);
    double t = t0;
    long step = 0;
    for (; step < n_steps; ++step) {
        for (std::size_t q = 0; q < 3 * s.n; ++q) {
            v_half[q] = s.vel[q] + 0.5 * dt * s.force[q] * s.inv_mass[q / 3];
            w_half[q] = s.omg[q] + 0.5 * dt * s.torque[q] * s.inv_inertia[q / 3];
        }
        implicit_kick(v_half.data(), w_half.data());
        double longest = 0.0;
        for (std::size_t i = 0; i < s.n; ++i) {
            for (int d = 0; d < 3; ++d) {
                const std::size_t q = 3 * i + d;
                s.pos[q] += dt * v_half[q];
                moved[q] += dt * v_half[q];
            }
            longest = std::max(longest, moved[3 * i] * moved[3 * i] +
                                            moved[3 * i + 1] * moved[3 * i + 1] +
                                            moved[3 * i + 2] * moved[3 * i + 2]);
        }
        t = t0 + static_cast<double>(step + 1) * dt;
        const Box box = box_at(s, t);
        if (box.kind == BoxKind::LeesEdwards) {
            // keep centres in the primary box: crossing y shifts x and the x velocity
            const double strain_Ly = s.protocol.strain(t) * box.L[1];
            for (std::size_t i = 0; i < s.n; ++i) {
                const double k = std::floor(s.pos[3 * i + 1] / box.L[1] + 0.5);
                if (k != 0.0) {
                    s.pos[3 * i + 1] -= k * box.L[1];
                    s.pos[3 * i] -= k * strain_Ly;
                    v_half[3 * i] -= k * box.velocity_jump;
                }
            }
        }
        // stop while the lists are still valid (same criterion as the Python engine)
        const WallState w = walls_at(s, t);
        const double wall_moved =
            std::max(std::fabs(w.disp[0] - wall0.disp[0]), std::fabs(w.disp[1] - wall0.disp[1]));
        double shift = std::fabs(box.x_offset - box0.x_offset);
        shift = std::min(shift, box.L[0] - shift);
        if (box.kind != BoxKind::LeesEdwards)
            shift = 0.0;
        // (lattice walls need no candidate list: their motion does not age the lists)
        const double partners_moved = s.lattice_walls ? 0.0 : wall_moved;
        const bool lists_aged =
            2.0 * std::sqrt(longest) + std::max(partners_moved, shift) >= 0.9 * skin;
        forces(v_half.data(), w_half.data(), t);
        for (std::size_t q = 0; q < 3 * s.n; ++q) {
            s.vel[q] = v_half[q] + 0.5 * dt * s.force[q] * s.inv_mass[q / 3];
            s.omg[q] = w_half[q] + 0.5 * dt * s.torque[q] * s.inv_inertia[q / 3];
        }
        implicit_kick(s.vel, s.omg);
        if (lists_aged) {
            ++step;
            break;
        }
    }
    stats.steps = step;
    return stats;
}

} // namespace confsusp
