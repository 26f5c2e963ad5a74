// Rough walls of particles on a periodic lattice, whose particles near a sphere are found
// by index arithmetic instead of from a candidate list: the inertial loop (dynamics.hpp)
// and the force evaluation of the overdamped engine and of the samples (wall_forces.hpp).
#pragma once

#include <cmath>

#include "box.hpp"
#include "core/vec3.hpp"

namespace confsusp {

// A rough wall of particles on a periodic lattice (cell.WallLattice): particle (ix, iz) at
// x = (ix + 1/2) sx + (iz mod 2) row_shift + u(t), y, z = (iz + 1/2) sz, radius r_w,
// with nx sx = Lx and nz sz = Lz. The spheres' partners on it are found by index
// arithmetic at every evaluation instead of from a candidate list.
struct LatticeWall {
    double y = 0.0, radius = 0.0, spacing_x = 1.0, spacing_z = 1.0, row_shift = 0.0;
    long nx = 0, nz = 0;
};

// Calls visit(r_ip, a_w) for every particle of lattice wall `wall` (displaced by u along
// x) within `reach` of the sphere at x_i (r_ip = x_i - x_p, the nearest image), in row
// and column order. Only the rows and columns that the disc of the sphere's reach cuts
// are visited: a handful of sites where a candidate list holds a hundred.
template <class Visit>
inline void visit_lattice_partners(const LatticeWall& wall, double u, const Box& box,
                                   const Vec3& x_i, double reach, Visit&& visit) {
    const double dy = x_i.y - wall.y;
    // (a non-finite centre would turn the index bounds below into undefined conversions)
    if (!(std::fabs(dy) <= reach) || !std::isfinite(x_i.x) || !std::isfinite(x_i.z))
        return;
    const double rho = std::sqrt(reach * reach - dy * dy); // the disc's radius in x-z
    const long iz_lo = static_cast<long>(std::ceil((x_i.z - rho) / wall.spacing_z - 0.5));
    const long iz_hi = static_cast<long>(std::floor((x_i.z + rho) / wall.spacing_z - 0.5));
    for (long iz = iz_lo; iz <= iz_hi; ++iz) {
        const long row = ((iz % wall.nz) + wall.nz) % wall.nz;
        const double shift = (row % 2) * wall.row_shift + u;
        const double z_p = (static_cast<double>(row) + 0.5) * wall.spacing_z;
        const long ix_lo =
            static_cast<long>(std::ceil((x_i.x - shift - rho) / wall.spacing_x - 0.5));
        const long ix_hi =
            static_cast<long>(std::floor((x_i.x - shift + rho) / wall.spacing_x - 0.5));
        for (long ix = ix_lo; ix <= ix_hi; ++ix) {
            const long col = ((ix % wall.nx) + wall.nx) % wall.nx;
            Vec3 r_ip{x_i.x - ((static_cast<double>(col) + 0.5) * wall.spacing_x + shift), dy,
                      x_i.z - z_p};
            box.minimum_image(r_ip);
            visit(r_ip, wall.radius);
        }
    }
}

} // namespace confsusp
