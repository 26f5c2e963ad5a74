// Exchange of hard spheres with a reservoir: the grand-canonical Metropolis rule and the
// Carnahan-Starling reservoir that fixes its chemical potential.
//
// The reservoir is a bulk hard-sphere fluid at volume fraction phi_res. Its chemical
// potential enters only through the activity
//
//     z = rho_res exp(beta mu_ex(phi_res)),   rho_res = phi_res / (4/3 pi a^3),
//
// the number density of an ideal gas at the same chemical potential (the thermal
// wavelength cancels: z = exp(beta mu) / Lambda^3). Carnahan-Starling gives
//
//     beta mu_ex = (8 phi - 9 phi^2 + 3 phi^3) / (1 - phi)^3,
//     Z = p / (rho kT) = (1 + phi + phi^2 - phi^3) / (1 - phi)^3.
//
// Moves (trial positions uniform in the volume V the suspension can reach; beta dU the
// energy change over kT, +inf for an insertion that overlaps a sphere):
//
//     insertion  N -> N + 1:  acc = min(1, z V / (N + 1) exp(-beta dU)),
//     deletion   N -> N - 1:  acc = min(1, N / (z V) exp(-beta dU)),
//
// which satisfy detailed balance with the grand-canonical weight z^N / N! exp(-beta U).
// Several species: draw the species of an insertion with probability z_s / z_total and
// delete a particle chosen uniformly among all N; the same two rules with z = z_total
// then hold for every species (the species factors z_s / z_total cancel), and a
// particle of a species with z_s = 0 is never deleted.
#pragma once

#include <cmath>
#include <cstddef>

namespace confsusp {

// Compressibility factor p / (rho kT) of the Carnahan-Starling fluid (0 <= phi < 1).
inline double carnahan_starling_z(double phi) {
    const double d = 1.0 - phi;
    return (1.0 + phi + phi * phi - phi * phi * phi) / (d * d * d);
}

// Excess chemical potential beta mu_ex of the Carnahan-Starling fluid (0 <= phi < 1).
inline double carnahan_starling_mu_excess(double phi) {
    const double d = 1.0 - phi;
    return (8.0 * phi - 9.0 * phi * phi + 3.0 * phi * phi * phi) / (d * d * d);
}

// Beyond this, exp(-x) is treated as 0 (and exp(x) as infinite): no overflow, and a NaN
// energy (an insertion on a wall plane) is rejected.
constexpr double kGcExponentLimit = 700.0;

// Metropolis acceptance of inserting a particle into a state of n_before particles.
inline double gc_insert_acceptance(double z, double volume, std::size_t n_before,
                                   double beta_du) {
    if (!(beta_du < kGcExponentLimit))
        return 0.0;
    const double a = z * volume / static_cast<double>(n_before + 1) * std::exp(-beta_du);
    return a < 1.0 ? a : 1.0;
}

// Metropolis acceptance of deleting one of n_before particles (beta_du = -beta U of the
// removed particle's interactions).
inline double gc_delete_acceptance(double z, double volume, std::size_t n_before,
                                   double beta_du) {
    if (n_before == 0 || !(beta_du < kGcExponentLimit))
        return 0.0;
    if (-beta_du > kGcExponentLimit)
        return 1.0;
    const double a = static_cast<double>(n_before) / (z * volume) * std::exp(-beta_du);
    return a < 1.0 ? a : 1.0;
}

} // namespace confsusp
