// Pairwise lubrication between two near-contacting spheres.
//
// Kinematics of a pair i, j (radii a_i, a_j; r_ij = x_i - x_j; n = r_ij/|r_ij|
// points from j to i; h = |r_ij| - a_i - a_j):
//   normal approach      w_n = (v_i - v_j) . n
//   sliding              q_t = (I - nn).(v_i - v_j) + n x (l_i w_i + l_j w_j)
//   rolling (pumping)    q_r = (I - nn).(w_i - w_j)
// with lever arms l_i = a_i |r| / (a_i + a_j) (the distances from the centres to the
// point that divides the line of centres in the ratio of the radii). q_t is the
// relative velocity of the two surfaces at the gap; scaling the levers by
// |r|/(a_i + a_j) makes it vanish exactly for rigid rotation of the pair, so the
// model is objective (no force or torque under any rigid-body motion).
//
// The dissipated power is a positive quadratic form in these objective rates,
//   P = eta_f [ R_sq w_n^2 + R_sh |q_t|^2 + R_pu |q_r|^2 - 2 R_c q_t . (n x q_r) ],
// and the force and torques follow as F = -(1/2) dP/dv, T = -(1/2) dP/dw. The
// resistance matrix is therefore symmetric positive semi-definite by construction.
// The four coefficients are fixed by matching the singular (1/xi and ln 1/xi)
// parts of the exact two-sphere resistance functions X^A, Y^A, Y^B and Y^C of
// Jeffrey & Onishi (1984), with xi = 2h/(a_i + a_j):
//   R_sq = 6 pi a_i [g1/xi + g2 L + g3 xi L]            (X^A_11, "squeeze")
//   R_sh = 6 pi a_i [y2 L + y3 xi L]                    (Y^A_11, "shear")
//   R_c  = (6 pi a_i^2 y2 - 4 pi a_i^2 b2) L            (Y^B_11, sliding-rolling coupling)
//   R_pu = pi a_i^3 (8 c2 + 6 y2 - 8 b2) L              (Y^C_11, "pump")
// where L = ln(1/xi), lambda = a_j/a_i, and g*, y2, y3, b2 = -yb11_g2, c2 = yc11_g2
// are the coefficients in two_sphere.hpp. With these, every one of X^A_11, X^A_12,
// Y^A_11, Y^A_12, Y^B_11, Y^B_12, Y^C_11, Y^C_12 (and the 22 couplings by the
// lambda -> 1/lambda symmetry) is reproduced at leading order. R_c vanishes for
// equal spheres. This corrects the seed paper's typeset resistances (DESIGN.md 3.3).
//
// The gap is regularised, h_eff = max(h, h_min), and lubrication is omitted for
// h > h_max. Both are lengths given as multiples of a reference length of the pair
// (the reduced radius a_i a_j/(a_i + a_j) by default, as in the seed).
//
// Optional forms, for comparison with other codes (LubricationParams::form, ::overlaps):
//   LeadingOrder: only the leading squeeze and shear terms, regularised by a shift
//       of the gap, as in LF_DEM (Mari, Seto, Morris & Denn 2014):
//         R_sq = 6 pi a_i g1 / (xi + delta),  R_sh = 6 pi a_i y2 ln(1/(xi + delta)),
//         R_c = R_pu = 0,  xi = 2 max(h, 0)/(a_i + a_j),  delta = 2 h_min/(a_i + a_j)
//       (h_min in length units; with the mean-radius gap scale delta is h_min itself),
//       i.e. the same expressions at h_eff = max(h, 0) + h_min.
//   LeadingSingular: the leading singular term of each of X^A, Y^A, Y^B and Y^C at the
//       same shifted gap: the LeadingOrder squeeze and shear plus the coupling and pump
//       of the default form with L = ln(1/(xi + delta)),
//         R_c = (6 y2 - 4 b2) pi a_i^2 L,  R_pu = (8 c2 + 6 y2 - 8 b2) pi a_i^3 L,
//       which is the lubrication of LF_DEM's lubrication_model = "tangential" (its
//       XA, YA, YB, YC with 1/(xi + delta) and log(1/(xi + delta))).
//   overlaps = false: no lubrication for overlapping pairs (h < 0).
#pragma once

#include <algorithm>
#include <cmath>

#include "two_sphere.hpp"
#include "vec3.hpp"

namespace confsusp {

constexpr double kPi = 3.14159265358979323846;

// Which length the lubrication thresholds h_min and h_max are measured in.
enum class GapScale : int {
    ReducedRadius = 0, // a_i a_j / (a_i + a_j)   (the seed's convention)
    MeanRadius = 1,    // (a_i + a_j) / 2         (LF_DEM's convention)
};

// Which resistances and which regularisation the pair lubrication uses.
enum class LubricationForm : int {
    JeffreyOnishi = 0, // the singular parts of X^A, Y^A, Y^B, Y^C at max(h, h_min) (seed)
    LeadingOrder = 1,  // g1/(xi + delta) squeeze and y2 ln(1/(xi + delta)) shear only
    LeadingSingular = 2, // LeadingOrder plus the leading (log) coupling and pump terms
};

// Whether the form regularises by shifting the gap, h_eff = max(h, 0) + h_min.
inline bool shifts_gap(LubricationForm form) { return form != LubricationForm::JeffreyOnishi; }

struct LubricationParams {
    double viscosity = 1.0; // eta_f
    double h_min = 0.002;   // inner regularisation, in units of the gap scale
    double h_max = 0.1;     // lubrication range, in units of the gap scale
    GapScale gap_scale = GapScale::ReducedRadius;
    LubricationForm form = LubricationForm::JeffreyOnishi;
    bool overlaps = true; // lubricate overlapping pairs (at the regularised gap)
    // false: the squeeze term (-eta R_sq w_n n) is left out of the pair force, for an
    // integrator that applies it implicitly (core/implicit_squeeze.hpp); the pair results
    // still report eta R_sq and n
    bool squeeze_in_force = true;
    // false: the whole lubrication (every mode) is left out of the pair force and torques,
    // for an integrator that applies it implicitly (core/implicit_lubrication.hpp); the
    // pair results still report the geometry and the resistances
    bool lubrication_in_force = true;
};

// A partner this many times larger than sphere i is treated as a plane. (The expansion
// in xi = 2h/(a_i + a_j) is not uniform in lambda: its log terms would grow like
// ln(lambda); the plane limit uses ln(a_i / h), Cox & Brenner 1967, O'Neill 1964.)
// Between lambda ~ 10 and this switch the model keeps the sphere-sphere form, whose
// log terms overestimate the plane limit; use such size ratios with care.
constexpr double kPlaneRatio = 1.0e4;

// Gap scale of the pair; a plane partner has the scale of the sphere in both modes.
inline double gap_scale_length(GapScale scale, double a_i, double a_j) {
    if (a_j > kPlaneRatio * a_i)
        return a_i;
    if (a_i > kPlaneRatio * a_j)
        return a_j;
    return scale == GapScale::ReducedRadius ? a_i * a_j / (a_i + a_j) : 0.5 * (a_i + a_j);
}

// The four pair resistances (without the viscosity), evaluated at the regularised gap.
struct PairResistance {
    double squeeze = 0.0;  // R_sq [length]
    double shear = 0.0;    // R_sh [length]
    double coupling = 0.0; // R_c  [length^2]
    double pump = 0.0;     // R_pu [length^3]
};

// Resistances for radii a_i, a_j at surface gap h_eff (> 0): sphere i is "1".
// Resistances of sphere i (radius a) at gap h_eff from a plane: the lambda -> infinity
// limit of the coefficients below, with xi = h / a:
//   X^A = 1/xi + (1/5) L + (1/21) xi L,  Y^A = (8/15) L + (64/375) xi L,
//   Y^B -> -(1/5) L,  Y^C -> (2/5) L,   L = ln(1/xi).
inline PairResistance plane_resistance(double a, double h_eff) {
    const double xi = h_eff / a;
    const double L = two_sphere::log_inverse_gap(xi);
    const double y2 = 8.0 / 15.0, b2 = 0.2, c2 = 0.4;
    PairResistance r;
    r.squeeze = 6.0 * kPi * a * (1.0 / xi + 0.2 * L + xi * L / 21.0);
    r.shear = 6.0 * kPi * a * (y2 * L + 64.0 / 375.0 * xi * L);
    r.coupling = (6.0 * y2 - 4.0 * b2) * kPi * a * a * L;
    r.pump = (8.0 * c2 + 6.0 * y2 - 8.0 * b2) * kPi * a * a * a * L;
    return r;
}

inline PairResistance pair_resistance(const two_sphere::Coefficients& c, double a_i, double a_j,
                                      double h_eff) {
    if (a_j > kPlaneRatio * a_i)
        return plane_resistance(a_i, h_eff);
    const double xi = 2.0 * h_eff / (a_i + a_j);
    const double L = two_sphere::log_inverse_gap(xi);
    const double xiL = xi * L;
    const double y2 = c.ya_g2, b2 = -c.yb_g2, c2 = c.yc_g2;
    PairResistance r;
    r.squeeze = 6.0 * kPi * a_i * (c.xa_g1 / xi + c.xa_g2 * L + c.xa_g3 * xiL);
    r.shear = 6.0 * kPi * a_i * (y2 * L + c.ya_g3 * xiL);
    r.coupling = (6.0 * y2 - 4.0 * b2) * kPi * a_i * a_i * L;
    r.pump = (8.0 * c2 + 6.0 * y2 - 8.0 * b2) * kPi * a_i * a_i * a_i * L;
    return r;
}

// Same, building the coefficients of lambda = a_j / a_i on the fly.
inline PairResistance pair_resistance(double a_i, double a_j, double h_eff) {
    return pair_resistance(two_sphere::Coefficients(a_j / a_i), a_i, a_j, h_eff);
}

// The LeadingOrder form at h_eff = max(h, 0) + h_min (so xi_eff = xi + delta): the
// leading squeeze and shear terms only; a plane partner: 1/xi and (8/15) ln(1/xi), xi = h/a.
// with_rotation (the LeadingSingular form) adds the leading coupling and pump terms.
inline PairResistance leading_order_resistance(const two_sphere::Coefficients& c, double a_i,
                                               double a_j, double h_eff,
                                               bool with_rotation = false) {
    PairResistance r;
    if (a_j > kPlaneRatio * a_i) {
        const double xi = h_eff / a_i;
        const double L = two_sphere::log_inverse_gap(xi);
        const double y2 = 8.0 / 15.0, b2 = 0.2, c2 = 0.4;
        r.squeeze = 6.0 * kPi * a_i / xi;
        r.shear = 6.0 * kPi * a_i * y2 * L;
        if (with_rotation) {
            r.coupling = (6.0 * y2 - 4.0 * b2) * kPi * a_i * a_i * L;
            r.pump = (8.0 * c2 + 6.0 * y2 - 8.0 * b2) * kPi * a_i * a_i * a_i * L;
        }
        return r;
    }
    const double xi = 2.0 * h_eff / (a_i + a_j);
    const double L = two_sphere::log_inverse_gap(xi);
    r.squeeze = 6.0 * kPi * a_i * c.xa_g1 / xi;
    r.shear = 6.0 * kPi * a_i * c.ya_g2 * L;
    if (with_rotation) {
        const double y2 = c.ya_g2, b2 = -c.yb_g2, c2 = c.yc_g2;
        r.coupling = (6.0 * y2 - 4.0 * b2) * kPi * a_i * a_i * L;
        r.pump = (8.0 * c2 + 6.0 * y2 - 8.0 * b2) * kPi * a_i * a_i * a_i * L;
    }
    return r;
}

// The resistances of the model's form.
inline PairResistance pair_resistance(const LubricationParams& p,
                                      const two_sphere::Coefficients& c, double a_i, double a_j,
                                      double h_eff) {
    if (p.form == LubricationForm::LeadingOrder)
        return leading_order_resistance(c, a_i, a_j, h_eff);
    if (p.form == LubricationForm::LeadingSingular)
        return leading_order_resistance(c, a_i, a_j, h_eff, true);
    return pair_resistance(c, a_i, a_j, h_eff);
}
inline PairResistance pair_resistance(const LubricationParams& p, double a_i, double a_j,
                                      double h_eff) {
    return pair_resistance(p, two_sphere::Coefficients(a_j / a_i), a_i, a_j, h_eff);
}

// A small cache of the size-ratio coefficients for force loops over mono-, bi- or
// tridisperse systems (polydisperse systems simply miss and rebuild them).
class CoefficientCache {
  public:
    const two_sphere::Coefficients& get(double a_i, double a_j) {
        for (int k = 0; k < used_; ++k)
            if (key_i_[k] == a_i && key_j_[k] == a_j)
                return value_[k];
        const int slot = used_ < kSlots ? used_++ : (next_++ % kSlots);
        key_i_[slot] = a_i;
        key_j_[slot] = a_j;
        value_[slot] = two_sphere::Coefficients(a_j / a_i);
        return value_[slot];
    }

  private:
    static constexpr int kSlots = 8;
    double key_i_[kSlots] = {};
    double key_j_[kSlots] = {};
    two_sphere::Coefficients value_[kSlots] = {
        two_sphere::Coefficients(1.0), two_sphere::Coefficients(1.0),
        two_sphere::Coefficients(1.0), two_sphere::Coefficients(1.0),
        two_sphere::Coefficients(1.0), two_sphere::Coefficients(1.0),
        two_sphere::Coefficients(1.0), two_sphere::Coefficients(1.0)};
    int used_ = 0;
    int next_ = 0;
};

// Geometry of a pair within lubrication range; `active` is false beyond h_max.
struct PairGeometry {
    bool active = false;
    Vec3 n;           // unit vector from j to i
    double r = 0.0;   // centre-to-centre distance
    double h = 0.0;   // surface gap (negative when overlapping)
    double h_eff = 0.0;
    double lever_i = 0.0, lever_j = 0.0;
};

// The geometry from the pair's constants: inv_sum = 1 / (a_i + a_j) and the range
// h_max_s = h_max * scale, h_min_s = h_min * scale in units of length (scale from
// gap_scale_length). Force loops build these once per species pair.
// form and overlaps as in LubricationParams (the defaults are the seed's).
inline PairGeometry lubrication_geometry_scaled(const Vec3& r_ij, double r, double a_i,
                                                double a_j, double inv_sum, double h_max_s,
                                                double h_min_s,
                                                LubricationForm form = LubricationForm::JeffreyOnishi,
                                                bool overlaps = true) {
    PairGeometry g;
    g.r = r;
    g.h = g.r - a_i - a_j;
    if (g.h > h_max_s || g.r <= 0.0 || (!overlaps && g.h < 0.0))
        return g;
    g.active = true;
    g.n = (1.0 / g.r) * r_ij;
    g.h_eff = shifts_gap(form) ? std::max(g.h, 0.0) + h_min_s : std::max(g.h, h_min_s);
    g.lever_i = a_i * g.r * inv_sum;
    g.lever_j = a_j * g.r * inv_sum;
    return g;
}

// r: |r_ij| when the caller has it already (else it is computed).
inline PairGeometry lubrication_geometry(const Vec3& r_ij, double a_i, double a_j,
                                         const LubricationParams& p, double r = -1.0) {
    const double scale = gap_scale_length(p.gap_scale, a_i, a_j);
    return lubrication_geometry_scaled(r_ij, r >= 0.0 ? r : norm(r_ij), a_i, a_j,
                                       1.0 / (a_i + a_j), p.h_max * scale, p.h_min * scale,
                                       p.form, p.overlaps);
}

// Scalars of the 12x12 pair resistance matrix, R (v_i, w_i, v_j, w_j) = -(F_i, T_i, F_j, T_j)/eta.
// With N = nn, P = I - nn, X = [n x] (X v = n x v):
//   R_{F_i v_i} = squeeze N + shear P = -R_{F_i v_j}
//   R_{F_i w_i} =  b_i X,  R_{F_i w_j} = b_j X          (and F_j = -F_i)
//   R_{T_i w_i} = c_ii P,  R_{T_i w_j} = c_ij P,  R_{T_j w_j} = c_jj P
// and the transposes by symmetry (X^T = -X).
struct PairBlocks {
    double squeeze = 0.0, shear = 0.0;
    double b_i = 0.0, b_j = 0.0;
    double c_ii = 0.0, c_ij = 0.0, c_jj = 0.0;
};

inline PairBlocks pair_blocks(const PairGeometry& g, const PairResistance& R) {
    PairBlocks b;
    b.squeeze = R.squeeze;
    b.shear = R.shear;
    b.b_i = g.lever_i * R.shear - R.coupling;
    b.b_j = g.lever_j * R.shear + R.coupling;
    const double c_i = R.pump - g.lever_i * R.coupling;
    const double d_j = R.pump + g.lever_j * R.coupling;
    b.c_ii = b.b_i * g.lever_i + c_i;
    b.c_ij = b.b_i * g.lever_j - c_i;
    b.c_jj = b.b_j * g.lever_j + d_j;
    return b;
}

struct PairForceTorque {
    Vec3 force_i;  // force on i (the force on j is -force_i)
    Vec3 torque_i; // torque on i
    Vec3 torque_j; // torque on j
    double dissipation = 0.0; // power dissipated by the pair, >= 0
};

// Lubrication force and torques on the pair from its velocities. Valid for g.active.
inline PairForceTorque lubrication_force(const PairGeometry& g, const PairResistance& R,
                                         double viscosity, const Vec3& v_i, const Vec3& v_j,
                                         const Vec3& w_i, const Vec3& w_j,
                                         bool with_dissipation = true, bool with_squeeze = true) {
    const Vec3& n = g.n;
    const Vec3 dv = v_i - v_j;
    const double w_n = dot(dv, n);
    const Vec3 q_t = tangential(dv, n) + cross(n, g.lever_i * w_i + g.lever_j * w_j);
    const Vec3 q_r = tangential(w_i - w_j, n);
    const Vec3 n_x_qt = cross(n, q_t);
    const Vec3 n_x_qr = cross(n, q_r);
    PairForceTorque out;
    const double squeeze = with_squeeze ? R.squeeze : 0.0;
    out.force_i = -viscosity * (squeeze * w_n * n + R.shear * q_t - R.coupling * n_x_qr);
    out.torque_i = -viscosity * ((R.coupling - g.lever_i * R.shear) * n_x_qt +
                                 (R.pump - g.lever_i * R.coupling) * q_r);
    out.torque_j = -viscosity * (-(g.lever_j * R.shear + R.coupling) * n_x_qt -
                                 (R.pump + g.lever_j * R.coupling) * q_r);
    if (with_dissipation)
        out.dissipation = viscosity * (squeeze * w_n * w_n + R.shear * dot(q_t, q_t) +
                                       R.pump * dot(q_r, q_r) - 2.0 * R.coupling * dot(q_t, n_x_qr));
    return out;
}

// Fill the 6x6 blocks (row-major, rows F,T of the first index, columns v,w of the second)
// of the pair resistance matrix times the viscosity: ii, ij, ji, jj. A null pointer skips
// that block (the others are the same to the last bit).
inline void pair_resistance_blocks(const PairGeometry& g, const PairBlocks& b, double viscosity,
                                   double* ii, double* ij, double* ji, double* jj) {
    const double n[3] = {g.n.x, g.n.y, g.n.z};
    double N[9], P[9], X[9];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            N[3 * r + c] = n[r] * n[c];
            P[3 * r + c] = (r == c ? 1.0 : 0.0) - n[r] * n[c];
        }
    // X v = n x v
    X[0] = 0.0;   X[1] = -n[2]; X[2] = n[1];
    X[3] = n[2];  X[4] = 0.0;   X[5] = -n[0];
    X[6] = -n[1]; X[7] = n[0];  X[8] = 0.0;
    const double mu = viscosity;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            const int k = 3 * r + c;
            const double A = mu * (b.squeeze * N[k] + b.shear * P[k]);
            // translation-translation, force from rotation (upper right), torque from
            // translation (lower left), rotation-rotation
            const double Xk = X[k], XTk = X[3 * c + r];
            if (ii) {
                ii[6 * r + c] = A;
                ii[6 * r + (c + 3)] = mu * b.b_i * Xk;
                ii[6 * (r + 3) + c] = mu * b.b_i * XTk;
                ii[6 * (r + 3) + (c + 3)] = mu * b.c_ii * P[k];
            }
            if (ij) {
                ij[6 * r + c] = -A;
                ij[6 * r + (c + 3)] = mu * b.b_j * Xk;
                ij[6 * (r + 3) + c] = -mu * b.b_i * XTk;
                ij[6 * (r + 3) + (c + 3)] = mu * b.c_ij * P[k];
            }
            if (ji) {
                ji[6 * r + c] = -A;
                ji[6 * r + (c + 3)] = -mu * b.b_i * Xk;
                ji[6 * (r + 3) + c] = mu * b.b_j * XTk;
                ji[6 * (r + 3) + (c + 3)] = mu * b.c_ij * P[k];
            }
            if (jj) {
                jj[6 * r + c] = A;
                jj[6 * r + (c + 3)] = -mu * b.b_j * Xk;
                jj[6 * (r + 3) + c] = -mu * b.b_j * XTk;
                jj[6 * (r + 3) + (c + 3)] = mu * b.c_jj * P[k];
            }
        }
}

} // namespace confsusp
