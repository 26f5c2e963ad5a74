// Fast per-pair kernel of the force loops (the embedded engine's and the HOOMD-blue
// component's).
//
// The same arithmetic as confsusp::pair_interaction (core/pair_physics.hpp), in the same
// order, with the per-species work done once per call instead of once per pair:
//   * every particle gets a species index (distinct radii; at most kMaxSpecies), and the
//     constants of each species pair (a_i + a_j, 1/(a_i + a_j), the gap scale and
//     h_min, h_max in it, the reduced radius, the size-ratio coefficients) are built
//     once with the very expressions the core evaluates per pair, so they are bitwise
//     the values the core would compute;
//   * a pair beyond both the contact and the lubrication range is rejected on |r|^2
//     with a relative margin of 1e-12 before any square root, and only pairs inside
//     that margin take the core's exact tests (so the set of pairs is unchanged);
//   * the core's pair_resistance and lubrication_force are called inline.
// Systems with more distinct radii than kMaxSpecies (polydisperse) use the core's
// pair_interaction with its coefficient cache, as before.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "pair_physics.hpp"

namespace confsusp {

// Constants of one species pair (i of species s, j of species t).
struct PairTypeConstants {
    double a_i = 0.0, a_j = 0.0;
    double sum = 0.0;       // a_i + a_j
    double inv_sum = 0.0;   // 1 / (a_i + a_j)
    double a_red = 0.0;     // a_i a_j / (a_i + a_j) (contact law)
    double h_max_s = 0.0;   // h_max * gap scale
    double h_min_s = 0.0;   // h_min * gap scale
    double reject_r2 = 0.0; // |r|^2 above which the pair neither touches nor lubricates
    two_sphere::Coefficients coeff{1.0};
};

class PairTypeTable {
  public:
    static constexpr int kMaxSpecies = 6;

    // Builds the table for these radii; usable() is false when there are too many species.
    PairTypeTable(const double* radius, std::size_t n, const LubricationParams& lub,
                  bool with_lubrication)
        : species_(n) {
        for (std::size_t k = 0; k < n; ++k) {
            int s = 0;
            while (s < ns_ && radii_[s] != radius[k])
                ++s;
            if (s == ns_) {
                if (ns_ == kMaxSpecies) {
                    usable_ = false;
                    return;
                }
                radii_[ns_++] = radius[k];
            }
            species_[k] = static_cast<int8_t>(s);
        }
        for (int s = 0; s < ns_; ++s)
            for (int t = 0; t < ns_; ++t) {
                PairTypeConstants& c = types_[s * kMaxSpecies + t];
                const double a_i = radii_[s], a_j = radii_[t];
                c.a_i = a_i;
                c.a_j = a_j;
                c.sum = a_i + a_j;
                c.inv_sum = 1.0 / (a_i + a_j);
                c.a_red = a_i * a_j / (a_i + a_j);
                const double scale = gap_scale_length(lub.gap_scale, a_i, a_j);
                c.h_max_s = lub.h_max * scale;
                c.h_min_s = lub.h_min * scale;
                c.coeff = two_sphere::Coefficients(a_j / a_i);
                // beyond max(contact, lubrication) reach, with a margin far above round-off
                double reach = c.sum;
                if (with_lubrication)
                    reach = std::max(reach, c.sum + std::max(c.h_max_s, 0.0));
                reach *= 1.0 + 1e-12;
                c.reject_r2 = reach * reach;
            }
        usable_ = true;
    }

    bool usable() const { return usable_; }
    const PairTypeConstants& get(std::size_t i, std::size_t j) const {
        return types_[species_[i] * kMaxSpecies + species_[j]];
    }

  private:
    std::vector<int8_t> species_;
    double radii_[kMaxSpecies] = {};
    PairTypeConstants types_[kMaxSpecies * kMaxSpecies];
    int ns_ = 0;
    bool usable_ = false;
};

// Result of one pair; the fields are meaningful only where the flags say so.
struct FastPairResult {
    bool lubricated = false;
    bool in_contact = false;
    double overlap = 0.0;
    Vec3 force_hydro_i, force_contact_i;
    Vec3 torque_i, torque_j;
    double squeeze = 0.0; // eta_f R_sq and n of a lubricated pair (see PairResult)
    Vec3 normal;
    PairResistance resistance; // eta_f times the resistances and the levers (see PairResult)
    double lever_i = 0.0, lever_j = 0.0;
};

// Equal to pair_interaction(r_ij, c.a_i, c.a_j, ...) to the last bit (the same operations
// in the same order), except that a rejected pair returns before computing anything.
// The caller must use the fields only under the flags (others may be left unset).
template <bool kWithLubrication>
inline void fast_pair(const Vec3& r_ij, const PairTypeConstants& c, const Vec3& v_i,
                      const Vec3& v_j, const Vec3& w_i, const Vec3& w_j,
                      const LubricationParams& lub, const ContactParams& con, FastPairResult& out) {
    out.lubricated = false;
    out.in_contact = false;
    const double r2 = dot(r_ij, r_ij);
    if (r2 > c.reject_r2 || r2 <= 0.0) // (NaN goes on, as in the core)
        return;
    const double r = std::sqrt(r2);
    const double delta = c.sum - r;
    if (delta > 0.0) {
        out.in_contact = true;
        out.overlap = delta;
        out.force_contact_i = (contact_force_magnitude(con, delta, c.a_red) / r) * r_ij;
    }
    if (kWithLubrication) {
        const PairGeometry g = lubrication_geometry_scaled(
            r_ij, r, c.a_i, c.a_j, c.inv_sum, c.h_max_s, c.h_min_s, lub.form, lub.overlaps);
        if (!g.active)
            return;
        const PairResistance R = pair_resistance(lub, c.coeff, c.a_i, c.a_j, g.h_eff);
        set_lubrication_result(g, R, lub, v_i, v_j, w_i, w_j, out);
    }
}

} // namespace confsusp
