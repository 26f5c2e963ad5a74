// Bindings of the embedded engine's dynamics part (see module.cpp): the C++ velocity-Verlet
// loop of dynamics.hpp. The Python engine (hoomd_confsusp/shear.py) prepares the lists and
// checks the arguments; the checks here keep bad input from crashing the interpreter.
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>

#include "checks.hpp"
#include "core/implicit_lubrication.hpp"
#include "dynamics.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace confsusp;
using confsusp::bindings::Array1;
using confsusp::bindings::Array2;
using confsusp::bindings::check_shape_n3;
using confsusp::bindings::Index1;
using confsusp::bindings::make_box;

namespace {

using Mut2 = nb::ndarray<double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Mut1 = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Side1 = nb::ndarray<const int32_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

void check_pairs(const Index1& a, const Index1& b, std::size_t na, std::size_t nb_,
                 const char* name) {
    if (a.shape(0) != b.shape(0))
        throw std::invalid_argument(std::string(name) + ": index arrays differ in length");
    for (std::size_t k = 0; k < a.shape(0); ++k)
        if (a.data()[k] < 0 || b.data()[k] < 0 || static_cast<std::size_t>(a.data()[k]) >= na ||
            static_cast<std::size_t>(b.data()[k]) >= nb_)
            throw std::invalid_argument(std::string(name) + ": index out of range");
}

} // namespace

void register_dynamics(nb::module_& m) {
    m.def(
        "verlet_run",
        [](Mut2 pos, Mut2 vel, Mut2 omg, Mut2 force, Mut2 torque, Array1 radius, Array1 inv_mass,
           Array1 inv_inertia, Array1 drag_t, Array1 drag_r, Array2 partner_pos0,
           Array1 partner_radius, Side1 partner_side, Index1 ss_i, Index1 ss_j, Index1 sp_i,
           Index1 sp_k, double viscosity, double h_min, double h_max, int gap_scale, int form,
           bool overlaps, bool lubricate, bool lubricate_walls, int law, double stiffness, int kind,
           double Lx, double Ly, double Lz, bool bulk, bool both_walls_move, double H, double y0,
           double y1, bool oscillatory, double gamma0, double omega, double t0, double dt,
           long n_steps, double skin, bool implicit_squeeze, double squeeze_rtol, Array2 lattice,
           bool implicit_lubrication) {
            const std::size_t n = radius.shape(0), np_ = partner_radius.shape(0);
            for (auto* a : {&pos, &vel, &omg, &force, &torque})
                check_shape_n3(a->shape(0), a->shape(1), n, "state");
            for (const Array1* a : {&inv_mass, &inv_inertia, &drag_t, &drag_r})
                if (a->shape(0) != n)
                    throw std::invalid_argument("verlet_run: one entry per sphere expected");
            check_shape_n3(partner_pos0.shape(0), partner_pos0.shape(1), np_, "partner_pos0");
            if (partner_side.shape(0) != np_)
                throw std::invalid_argument("partner_side: one entry per partner expected");
            check_pairs(ss_i, ss_j, n, n, "pairs");
            check_pairs(sp_i, sp_k, n, np_, "wall pairs");
            if (!(dt > 0.0) || n_steps < 0 || !(skin > 0.0) || (gap_scale != 0 && gap_scale != 1) ||
                (form < 0 || form > 2) || (law != 0 && law != 1))
                throw std::invalid_argument("verlet_run: invalid dt, steps, skin or model code");
            VerletSystem s;
            s.n = n, s.m = np_;
            s.pos = pos.data(), s.vel = vel.data(), s.omg = omg.data();
            s.force = force.data(), s.torque = torque.data();
            s.radius = radius.data(), s.inv_mass = inv_mass.data();
            s.inv_inertia = inv_inertia.data(), s.drag_t = drag_t.data(), s.drag_r = drag_r.data();
            s.partner_pos0 = partner_pos0.data(), s.partner_radius = partner_radius.data();
            s.partner_side = partner_side.data();
            s.ss_i = ss_i.data(), s.ss_j = ss_j.data(), s.n_ss = ss_i.shape(0);
            s.sp_i = sp_i.data(), s.sp_k = sp_k.data(), s.n_sp = sp_i.shape(0);
            s.lub = {viscosity,
                     h_min,
                     h_max,
                     static_cast<GapScale>(gap_scale),
                     static_cast<LubricationForm>(form),
                     overlaps,
                     !implicit_squeeze};
            s.lub.lubrication_in_force = !implicit_lubrication;
            s.wall_lub = s.lub;
            s.implicit_squeeze = implicit_squeeze;
            s.implicit_lubrication = implicit_lubrication;
            if (!(squeeze_rtol > 0.0 && squeeze_rtol < 1.0))
                throw std::invalid_argument("verlet_run: squeeze_rtol must lie in (0, 1)");
            s.squeeze_rtol = squeeze_rtol;
            s.lubricate = lubricate, s.lubricate_walls = lubricate_walls;
            s.con = {static_cast<ContactLaw>(law), stiffness};
            s.box = make_box(kind, Lx, Ly, Lz, 0.0, 0.0);
            s.bulk = bulk, s.both_walls_move = both_walls_move;
            s.H = H, s.y0 = y0, s.y1 = y1;
            s.protocol = {oscillatory, gamma0, omega};
            // lattice walls: rows (y, radius, spacing_x, spacing_z, row_shift, nx, nz) of the
            // bottom and top wall, or no rows (the candidate lists sp_i, sp_k instead)
            if (lattice.shape(0) != 0) {
                if (lattice.shape(0) != 2 || lattice.shape(1) != 7)
                    throw std::invalid_argument("lattice: two rows of 7 numbers expected");
                if (bulk || np_ != 0)
                    throw std::invalid_argument("lattice: walls, and no candidate partners");
                s.lattice_walls = true;
                for (int k = 0; k < 2; ++k) {
                    const double* r = lattice.data() + 7 * k;
                    LatticeWall& wall = s.lattice[k];
                    wall.y = r[0], wall.radius = r[1], wall.spacing_x = r[2];
                    wall.spacing_z = r[3], wall.row_shift = r[4];
                    wall.nx = static_cast<long>(r[5]), wall.nz = static_cast<long>(r[6]);
                    if (!(wall.radius > 0.0 && wall.spacing_x > 0.0 && wall.spacing_z > 0.0) ||
                        wall.nx < 1 || wall.nz < 1 ||
                        std::fabs(wall.nx * wall.spacing_x - Lx) > 1e-9 * Lx ||
                        std::fabs(wall.nz * wall.spacing_z - Lz) > 1e-9 * Lz)
                        throw std::invalid_argument(
                            "lattice: positive radius and spacings, nx sx = Lx, nz sz = Lz");
                }
            }
            VerletRunStats stats;
            {
                nb::gil_scoped_release release;
                stats = verlet_run(s, t0, dt, n_steps, skin, confsusp::bindings::num_threads());
            }
            return nb::make_tuple(stats.steps, stats.squeeze_iterations,
                                  stats.squeeze_max_iterations);
        },
        "Velocity-Verlet steps of the inertial integrator (see plugin_src/embedded/dynamics.hpp);\n"
        "returns (steps, conjugate-gradient iterations of the implicit kicks, their maximum).\n"
        "implicit_squeeze: the squeeze backward-Euler; implicit_lubrication: every lubrication\n"
        "mode (then implicit_squeeze only says that the squeeze is out of the explicit force).");

    m.def(
        "implicit_squeeze_solve",
        [](Index1 term_i, Index1 term_j, Array2 normal, Array1 resistance, Array1 frame_velocity,
           Array1 inv_mass, double tau, Mut2 vel, double rtol, std::optional<Mut1> correction) {
            const std::size_t n = inv_mass.shape(0), k = term_i.shape(0);
            check_shape_n3(vel.shape(0), vel.shape(1), n, "vel");
            if (correction && correction->shape(0) != 3 * n)
                throw std::invalid_argument("implicit_squeeze_solve: correction: 3 per sphere");
            check_shape_n3(normal.shape(0), normal.shape(1), k, "normal");
            if (term_j.shape(0) != k || resistance.shape(0) != k || frame_velocity.shape(0) != k)
                throw std::invalid_argument("implicit_squeeze_solve: term arrays differ in length");
            std::vector<SqueezeTerm> terms(k);
            for (std::size_t t = 0; t < k; ++t) {
                const int32_t i = term_i.data()[t], j = term_j.data()[t];
                if (i < 0 || static_cast<std::size_t>(i) >= n || j >= static_cast<int32_t>(n) ||
                    j == i)
                    throw std::invalid_argument("implicit_squeeze_solve: term index out of range");
                terms[t] = {i, j, Vec3{normal(t, 0), normal(t, 1), normal(t, 2)},
                            resistance.data()[t], frame_velocity.data()[t]};
            }
            const SqueezeSolveResult r =
                solve_implicit_squeeze(terms, inv_mass.data(), n, tau, vel.data(), rtol, 1000,
                                       correction ? correction->data() : nullptr);
            return nb::make_tuple(r.iterations, r.residual, r.converged);
        },
        "term_i"_a, "term_j"_a, "normal"_a, "resistance"_a, "frame_velocity"_a, "inv_mass"_a,
        "tau"_a, "vel"_a, "rtol"_a, "correction"_a = nb::none(),
        "One backward-Euler squeeze kick (plugin_src/core/implicit_squeeze.hpp), in place on vel;\n"
        "term_j < 0: a partner of prescribed velocity. Returns (iterations, residual, converged).\n"
        "correction (3N, or None): in, a guess of v' - v; out, v' - v.");

    m.def(
        "implicit_lubrication_solve",
        [](Index1 term_i, Index1 term_j, Array2 normal, Array2 levers, Array2 resistances,
           Array2 frame_velocity, Array1 inv_mass, Array1 inv_inertia, double tau, Mut2 vel,
           Mut2 omg, double rtol, int max_iter, std::optional<Mut1> correction,
           bool squeeze_network) {
            const std::size_t n = inv_mass.shape(0), k = term_i.shape(0);
            if (correction && correction->shape(0) != 6 * n)
                throw std::invalid_argument(
                    "implicit_lubrication_solve: correction: 6 per sphere (v, w)");
            check_shape_n3(vel.shape(0), vel.shape(1), n, "vel");
            check_shape_n3(omg.shape(0), omg.shape(1), n, "omg");
            check_shape_n3(normal.shape(0), normal.shape(1), k, "normal");
            check_shape_n3(frame_velocity.shape(0), frame_velocity.shape(1), k, "frame_velocity");
            if (inv_inertia.shape(0) != n)
                throw std::invalid_argument(
                    "implicit_lubrication_solve: inv_inertia: one per sphere");
            if (term_j.shape(0) != k || levers.shape(0) != k || levers.shape(1) != 2 ||
                resistances.shape(0) != k || resistances.shape(1) != 4)
                throw std::invalid_argument(
                    "implicit_lubrication_solve: term_j (K,), levers (K, 2), resistances (K, 4)");
            std::vector<LubricationTerm> terms(k);
            for (std::size_t t = 0; t < k; ++t) {
                const int32_t i = term_i.data()[t], j = term_j.data()[t];
                if (i < 0 || static_cast<std::size_t>(i) >= n || j >= static_cast<int32_t>(n) ||
                    j == i)
                    throw std::invalid_argument(
                        "implicit_lubrication_solve: term index out of range");
                LubricationTerm& term = terms[t];
                term.i = i, term.j = j;
                term.g.active = true;
                term.g.n = Vec3{normal(t, 0), normal(t, 1), normal(t, 2)};
                term.g.lever_i = levers(t, 0), term.g.lever_j = levers(t, 1);
                term.R = {resistances(t, 0), resistances(t, 1), resistances(t, 2),
                          resistances(t, 3)};
                term.u = Vec3{frame_velocity(t, 0), frame_velocity(t, 1), frame_velocity(t, 2)};
            }
            LubricationSolveResult r;
            {
                nb::gil_scoped_release release;
                r = solve_implicit_lubrication(
                    terms, inv_mass.data(), inv_inertia.data(), n, tau, vel.data(), omg.data(),
                    rtol, max_iter, correction ? correction->data() : nullptr, squeeze_network);
            }
            return nb::make_tuple(r.iterations, r.residual, r.converged);
        },
        "term_i"_a, "term_j"_a, "normal"_a, "levers"_a, "resistances"_a, "frame_velocity"_a,
        "inv_mass"_a, "inv_inertia"_a, "tau"_a, "vel"_a, "omg"_a, "rtol"_a = 1e-6,
        "max_iter"_a = 1000, "correction"_a = nb::none(), "squeeze_network"_a = true,
        "One backward-Euler kick of the whole pair lubrication\n"
        "(plugin_src/core/implicit_lubrication.hpp), in place on vel and omg; levers (l_i, l_j),\n"
        "resistances (R_sq, R_sh, R_c, R_pu) times the viscosity; term_j < 0: a partner of\n"
        "prescribed velocity frame_velocity, not rotating. Returns (iterations, residual,\n"
        "converged). correction (6N, or None): in, a guess of U' - U; out, U' - U.\n"
        "squeeze_network: precondition with the squeeze network solved (default) or with the\n"
        "6x6 diagonal blocks alone.");
}
