// Forces of a rough lattice wall on the suspension, for the overdamped engine and the
// samples (hoomd_confsusp/shear/forces.py): each sphere with the wall particles within
// reach (lattice_wall.hpp), the same pair physics and bookkeeping as the force loop over a
// candidate list (forces.hpp), without building the list.
#pragma once

#include <cstddef>

#include "core/pair_physics.hpp"
#include "forces.hpp"
#include "lattice_wall.hpp"

namespace confsusp {

struct LatticeWallTotals {
    ForceTotals pairs; // virials (r_ip = x_i - x_p, from the wall particle), counts, overlaps
    Vec3 wall_force;   // of the wall on the suspension, hydrodynamic plus contact
    double wall_contact_y = 0.0; // its contact part along y
};

// Adds the wall's forces and torques on the spheres to force_hydro, force_contact and
// torque (3 n each). The wall particles move at v_wall and sit displaced by u along x;
// a sphere's reach is a_i + a_w plus, where the wall lubricates, h_max times the gap scale
// (with the inertial loop's margin, so that pair_interaction's own test decides at the
// boundary). Spheres in order, their partners in row and column order.
inline LatticeWallTotals
lattice_wall_forces(const LatticeWall& wall, double u, const Vec3& v_wall, const Box& box,
                    std::size_t n, const double* pos, const double* vel, const double* omg,
                    const double* radius, const LubricationParams& lub, const ContactParams& con,
                    bool lubricate, double* force_hydro, double* force_contact, double* torque) {
    LatticeWallTotals out;
    CoefficientCache cache{};
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 x_i = load(pos, i), v_i = load(vel, i), w_i = load(omg, i);
        const double a_i = radius[i];
        double reach = a_i + wall.radius;
        if (lubricate)
            reach += std::max(0.0, lub.h_max * gap_scale_length(lub.gap_scale, a_i, wall.radius));
        visit_lattice_partners(
            wall, u, box, x_i, reach * (1.0 + 1e-9), [&](const Vec3& r_ip, double a_p) {
                const PairResult res = pair_interaction(r_ip, a_i, a_p, v_i, v_wall, w_i, Vec3{},
                                                        lub, con, lubricate, &cache);
                if (res.in_contact) {
                    add_contact_totals(res, r_ip, out.pairs);
                    add_to(force_contact, i, res.force_contact_i);
                    out.wall_force += res.force_contact_i;
                    out.wall_contact_y += res.force_contact_i.y;
                }
                if (res.lubricated) {
                    add_hydro_totals(res, r_ip, out.pairs);
                    add_to(force_hydro, i, res.force_hydro_i);
                    add_to(torque, i, res.torque_i);
                    out.wall_force += res.force_hydro_i;
                }
            });
    }
    return out;
}

} // namespace confsusp
