// One call per pair: lubrication and contact force, torques and the two virials.
// This is the function a HOOMD-blue ForceCompute and the embedded engine both call,
// so that the two engines produce the same numbers.
//
// Virial convention (HOOMD-blue's): W = r_ij (x) F_ij summed over pairs, with
// r_ij = x_i - x_j and F_ij the force on i from j. The Cauchy stress is
// sigma = -W / V (positive shear stress for a positive shear rate).
#pragma once

#include "contact.hpp"
#include "lubrication.hpp"
#include "vec3.hpp"

namespace confsusp {

struct PairResult {
    bool lubricated = false;
    bool in_contact = false;
    double overlap = 0.0;
    Vec3 force_hydro_i, force_contact_i; // on i; on j they are opposite
    Vec3 torque_i, torque_j;
    double squeeze = 0.0; // eta_f R_sq of a lubricated pair (the squeeze's coefficient)
    Vec3 normal;          // n = r_ij / |r_ij| of a lubricated pair
    // of a lubricated pair: the resistances times eta_f and the levers (what an implicit
    // integrator needs to apply the lubrication itself)
    PairResistance resistance;
    double lever_i = 0.0, lever_j = 0.0;
};

// The lubricated pair's part of a result (either kind): the force and torques at the
// velocities unless the model leaves them to an implicit integrator, and what that needs.
template <class Result>
inline void set_lubrication_result(const PairGeometry& g, const PairResistance& R,
                                   const LubricationParams& lub, const Vec3& v_i, const Vec3& v_j,
                                   const Vec3& w_i, const Vec3& w_j, Result& out) {
    out.lubricated = true;
    if (lub.lubrication_in_force) {
        const PairForceTorque ft =
            lubrication_force(g, R, lub.viscosity, v_i, v_j, w_i, w_j, false, lub.squeeze_in_force);
        out.force_hydro_i = ft.force_i;
        out.torque_i = ft.torque_i;
        out.torque_j = ft.torque_j;
    } else {
        out.force_hydro_i = Vec3{};
        out.torque_i = Vec3{};
        out.torque_j = Vec3{};
    }
    out.squeeze = lub.viscosity * R.squeeze;
    out.normal = g.n;
    out.resistance = {lub.viscosity * R.squeeze, lub.viscosity * R.shear,
                      lub.viscosity * R.coupling, lub.viscosity * R.pump};
    out.lever_i = g.lever_i;
    out.lever_j = g.lever_j;
}

inline PairResult pair_interaction(const Vec3& r_ij, double a_i, double a_j, const Vec3& v_i,
                                   const Vec3& v_j, const Vec3& w_i, const Vec3& w_j,
                                   const LubricationParams& lub, const ContactParams& con,
                                   bool with_lubrication = true,
                                   CoefficientCache* cache = nullptr) {
    PairResult out;
    const double r = norm(r_ij);
    if (r <= 0.0)
        return out;
    const double delta = a_i + a_j - r;
    if (delta > 0.0) {
        out.in_contact = true;
        out.overlap = delta;
        const double a_ij = a_i * a_j / (a_i + a_j);
        out.force_contact_i = (contact_force_magnitude(con, delta, a_ij) / r) * r_ij;
    }
    if (with_lubrication) {
        const PairGeometry g = lubrication_geometry(r_ij, a_i, a_j, lub, r);
        if (g.active) {
            const PairResistance R =
                cache ? pair_resistance(lub, cache->get(a_i, a_j), a_i, a_j, g.h_eff)
                      : pair_resistance(lub, a_i, a_j, g.h_eff);
            set_lubrication_result(g, R, lub, v_i, v_j, w_i, w_j, out);
        }
    }
    return out;
}

} // namespace confsusp
