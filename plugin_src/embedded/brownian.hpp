// Overdamped Brownian dynamics of hard spheres with the Heyes-Melrose rule (embedded
// engine). One step, given the free displacement dx_free of every sphere (Brownian
// noise sqrt(2 kT dt / zeta_i) W plus the affine background flow, computed by the
// caller):
//
//   1. x* = x + dx_free;
//   2. walls (slab only): each sphere within r_cut of a wall plane is moved by the
//      backward-Euler step of the force-shifted LJ wall (core/brownian_physics.hpp),
//      or, in explicit mode, by dt F(x) / zeta from the force before the step;
//   3. Heyes-Melrose: every pair overlapping at x* (after 2) is pushed apart along its
//      line of centres by its overlap, split in proportion to the mobilities; all
//      corrections are computed from the same configuration and then applied (a Jacobi
//      sweep). The equivalent pair force F = delta / (dt (1/zeta_i + 1/zeta_j)) gives
//      the hard-sphere virial W = sum_pairs r_ij (x) F_ij (core/contact.hpp). One sweep
//      is the seed's rule; a sphere pushed out of several overlaps at once can be pushed
//      into others, so further sweeps (set_hard_sphere_sweeps) repeat it until no pair
//      overlaps by more than a tolerance, each sweep's forces adding to the virial;
//   4. periodic wrapping (x, z; y with Lees-Edwards images), image counters.
//
// A Verlet list of pairs within `skin` of contact is kept and rebuilt when the largest
// accumulated displacement, the Lees-Edwards offset change and the affine box change
// could have brought an unlisted pair into contact.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "box.hpp"
#include "core/brownian_physics.hpp"
#include "core/contact.hpp"
#include "core/vec3.hpp"
#include "core/wall.hpp"
#include "neighbor.hpp"

namespace confsusp {

struct BrownianAccumulators {
    long steps = 0;
    Tensor3 stress_sum;          // sum over steps of W / V   [energy / volume]
    double inv_volume_sum = 0.0; // sum over steps of 1 / V
    double wall_bottom_sum = 0.0, wall_top_sum = 0.0; // sum of wall force per area
    long overlaps = 0;           // overlapping pairs, summed over steps
    double overlap_sum = 0.0;    // sum of overlaps
    double overlap_max = 0.0;    // largest overlap relative to a_i + a_j
    double overlap_max_abs = 0.0;
    long wall_contacts = 0;      // sphere-wall interactions, summed over steps
    double wall_penetration_max = 0.0; // largest r_cut - r (before the wall step)
    long rebuilds = 0;
    long sweeps = 0;            // Heyes-Melrose sweeps, summed over steps
    long sweeps_max = 0;        // most sweeps in one step
    long unconverged_steps = 0; // repeated sweeps: steps whose last sweep still found overlaps > tolerance
};

class BrownianEngine {
  public:
    BrownianEngine(const double* pos, const double* radius, const double* zeta, std::size_t n,
                   const Box& box, double skin)
        : n_(n), box_(box), skin_(skin), pos_(pos, pos + 3 * n), radius_(radius, radius + n),
          zeta_(zeta, zeta + n), image_(3 * n, 0), moved_(3 * n, 0.0), total_(3 * n, 0.0),
          corr_(3 * n, 0.0) {
        a_max_ = 0.0;
        for (std::size_t k = 0; k < n; ++k)
            a_max_ = std::max(a_max_, radius_[k]);
        wrap_all();
        stale_ = true;
    }

    // --- configuration -----------------------------------------------------------
    std::size_t size() const { return n_; }
    const std::vector<double>& positions() const { return pos_; }
    const std::vector<int32_t>& images() const { return image_; }
    const std::vector<double>& total_displacement() const { return total_; }
    const Box& box() const { return box_; }
    std::size_t n_pairs() const { return pairs_.i.size(); }

    void set_positions(const double* pos) {
        std::copy(pos, pos + 3 * n_, pos_.begin());
        wrap_all();
        stale_ = true;
    }
    // Force a pair-list rebuild at the next step (makes a run resumed from a checkpoint
    // sum in exactly the same order as an uninterrupted one).
    void invalidate_pairs() { stale_ = true; }
    void set_images(const int32_t* img) { std::copy(img, img + 3 * n_, image_.begin()); }
    void set_total_displacement(const double* d) { std::copy(d, d + 3 * n_, total_.begin()); }

    void set_walls(bool enabled, double y_bottom, double y_top, const WallLJParams& p,
                   bool implicit) {
        walls_ = enabled;
        y_bottom_ = y_bottom;
        y_top_ = y_top;
        wall_ = p;
        implicit_ = implicit;
    }

    // Lees-Edwards strain (unwrapped); the image offset is strain * Ly wrapped into the box.
    void set_strain(double strain) {
        if (!box_.periodic_y())
            return;
        budget_ += std::abs(strain - strain_) * box_.L[1];
        strain_ = strain;
        double off = strain * box_.L[1];
        off -= box_.L[0] * std::floor(off / box_.L[0] + 0.5);
        box_.x_offset = off;
    }

    // Affine rescaling of the periodic lengths (x, z) to Lx, Lz: positions are scaled
    // with the box (the compression protocol).
    void rescale(double Lx, double Lz) {
        const double sx = Lx / box_.L[0], sz = Lz / box_.L[2];
        for (std::size_t k = 0; k < n_; ++k) {
            pos_[3 * k] *= sx;
            pos_[3 * k + 2] *= sz;
        }
        box_.L[0] = Lx;
        box_.L[2] = Lz;
        // a listed-or-not pair within r_cut changes its separation by at most r_cut |1 - s|
        budget_ += (2.0 * a_max_ + skin_) * std::max(std::abs(1.0 - sx), std::abs(1.0 - sz));
        if (box_.periodic_y())
            set_strain(strain_);
    }

    double volume() const {
        const double Ly = walls_ ? (y_top_ - y_bottom_) : box_.L[1];
        return box_.L[0] * Ly * box_.L[2];
    }

    BrownianAccumulators take_accumulators() {
        BrownianAccumulators a = acc_;
        acc_ = BrownianAccumulators();
        return a;
    }

    // --- one step ----------------------------------------------------------------
    // Returns the largest overlap of this step relative to the contact distance a_i + a_j.
    // dgamma: strain increment of the background flow u_inf = gammadot y e_x over the
    // step; each sphere is advected by dgamma * y (y measured from the box centre).
    double step(const double* dx_free, double dt, double dgamma = 0.0) {
        if (!(dt > 0.0))
            throw std::invalid_argument("dt: must be positive");
        maybe_rebuild();
        const double area = box_.L[0] * box_.L[2];
        double f_bottom = 0.0, f_top = 0.0;

        // 1-2. free step and walls
        for (std::size_t k = 0; k < n_; ++k) {
            double* x = &pos_[3 * k];
            double d[3] = {dx_free[3 * k] + dgamma * x[1], dx_free[3 * k + 1], dx_free[3 * k + 2]};
            if (walls_ && !implicit_) {
                const double rb = x[1] - y_bottom_, rt = y_top_ - x[1];
                const double db = wall_explicit_displacement(wall_, rb, zeta_[k], dt);
                const double dtp = wall_explicit_displacement(wall_, rt, zeta_[k], dt);
                d[1] += db - dtp;
                if (db > 0.0) {
                    f_bottom += db * zeta_[k] / dt;
                    ++acc_.wall_contacts;
                    acc_.wall_penetration_max = std::max(acc_.wall_penetration_max, wall_.r_cut - rb);
                }
                if (dtp > 0.0) {
                    f_top += dtp * zeta_[k] / dt;
                    ++acc_.wall_contacts;
                    acc_.wall_penetration_max = std::max(acc_.wall_penetration_max, wall_.r_cut - rt);
                }
            }
            for (int c = 0; c < 3; ++c)
                x[c] += d[c];
            if (walls_ && implicit_) {
                const double y0 = x[1];
                const double rb = y0 - y_bottom_;
                if (rb < wall_.r_cut) {
                    const WallStep s = wall_implicit_step(wall_, rb, zeta_[k], dt);
                    x[1] = y_bottom_ + s.r;
                    f_bottom += s.force;
                    ++acc_.wall_contacts;
                    acc_.wall_penetration_max = std::max(acc_.wall_penetration_max, wall_.r_cut - rb);
                }
                const double rt = y_top_ - x[1];
                if (rt < wall_.r_cut) {
                    const WallStep s = wall_implicit_step(wall_, rt, zeta_[k], dt);
                    x[1] = y_top_ - s.r;
                    f_top += s.force;
                    ++acc_.wall_contacts;
                    acc_.wall_penetration_max = std::max(acc_.wall_penetration_max, wall_.r_cut - rt);
                }
                d[1] += x[1] - y0;
            }
            for (int c = 0; c < 3; ++c) {
                moved_[3 * k + c] += d[c];
                total_[3 * k + c] += d[c];
            }
        }

        // 3. Heyes-Melrose: the first sweep is the seed's rule; further sweeps (up to
        // max_sweeps_) remove what one Jacobi sweep leaves where a sphere overlaps several
        // neighbours at once, until a sweep finds no overlap above tolerance_ (a_i + a_j).
        // Each sweep's equivalent forces add to the virial.
        wrap_all();
        Tensor3 virial;
        const double rel_max = hard_sphere_sweep(dt, virial, true);
        double rel = rel_max;
        int sweeps = 1;
        while (sweeps < max_sweeps_ && rel > tolerance_) {
            wrap_all();
            rel = hard_sphere_sweep(dt, virial, false);
            ++sweeps;
        }
        acc_.overlap_max = std::max(acc_.overlap_max, rel_max);
        acc_.sweeps += sweeps;
        acc_.sweeps_max = std::max(acc_.sweeps_max, static_cast<long>(sweeps));
        if (max_sweeps_ > 1 && rel > tolerance_)
            ++acc_.unconverged_steps;

        // 4. wrap
        wrap_all();

        const double V = volume();
        for (int c = 0; c < 9; ++c)
            acc_.stress_sum.m[c] += virial.m[c] / V;
        acc_.inv_volume_sum += 1.0 / V;
        acc_.wall_bottom_sum += f_bottom / area;
        acc_.wall_top_sum += f_top / area;
        ++acc_.steps;
        return rel_max;
    }

    // Largest overlap of the current configuration over (a_i + a_j), from a fresh pair
    // list (the engine's own list and its summation order are left alone).
    double largest_overlap() const {
        NeighborParams p;
        p.range = 0.0;
        p.skin = 0.0;
        const PairList pl = build_pairs(pos_.data(), radius_.data(), n_, box_, p);
        double worst = 0.0;
        for (std::size_t q = 0; q < pl.i.size(); ++q) {
            const std::size_t i = pl.i[q], j = pl.j[q];
            Vec3 r{pos_[3 * i] - pos_[3 * j], pos_[3 * i + 1] - pos_[3 * j + 1],
                   pos_[3 * i + 2] - pos_[3 * j + 2]};
            box_.minimum_image(r);
            const double contact = radius_[i] + radius_[j];
            worst = std::max(worst, (contact - std::sqrt(dot(r, r))) / contact);
        }
        return worst;
    }

    // Heyes-Melrose sweeps per step: at most max_sweeps (1 = the seed's single pass),
    // stopping once a sweep finds no overlap above tolerance (a_i + a_j).
    void set_hard_sphere_sweeps(int max_sweeps, double tolerance) {
        if (max_sweeps < 1)
            throw std::invalid_argument("max_sweeps: must be at least 1");
        if (!(tolerance >= 0.0))
            throw std::invalid_argument("tolerance: must be non-negative");
        max_sweeps_ = max_sweeps;
        tolerance_ = tolerance;
    }

  private:
    // One Jacobi sweep of the Heyes-Melrose rule over the listed pairs: every pair that
    // overlaps in the current configuration is pushed apart by its overlap, all moves
    // computed from the same configuration, then applied. Adds the equivalent forces'
    // virial; returns the largest overlap found over (a_i + a_j). `first`: the step's
    // first sweep, whose overlaps are the step's statistics.
    double hard_sphere_sweep(double dt, Tensor3& virial, bool first) {
        maybe_rebuild();
        std::fill(corr_.begin(), corr_.end(), 0.0);
        double rel_max = 0.0;
        const std::size_t np = pairs_.i.size();
        for (std::size_t q = 0; q < np; ++q) {
            const std::size_t i = pairs_.i[q], j = pairs_.j[q];
            Vec3 r{pos_[3 * i] - pos_[3 * j], pos_[3 * i + 1] - pos_[3 * j + 1],
                   pos_[3 * i + 2] - pos_[3 * j + 2]};
            box_.minimum_image(r);
            const double contact = radius_[i] + radius_[j];
            const double r2 = dot(r, r);
            if (r2 >= contact * contact)
                continue;
            const double dist = std::sqrt(r2);
            const double delta = contact - dist;
            const HeyesMelrose hm = heyes_melrose(delta, zeta_[i], zeta_[j], dt);
            const Vec3 nrm = dist > 0.0 ? (1.0 / dist) * r : Vec3{0.0, 1.0, 0.0};
            for (int c = 0; c < 3; ++c) {
                const double nc = c == 0 ? nrm.x : (c == 1 ? nrm.y : nrm.z);
                corr_[3 * i + c] += hm.displacement_i * nc;
                corr_[3 * j + c] -= hm.displacement_j * nc;
            }
            add_outer(virial, r, hm.force * nrm);
            if (first) {
                ++acc_.overlaps;
                acc_.overlap_sum += delta;
                acc_.overlap_max_abs = std::max(acc_.overlap_max_abs, delta);
            }
            rel_max = std::max(rel_max, delta / contact);
        }
        for (std::size_t k = 0; k < 3 * n_; ++k) {
            pos_[k] += corr_[k];
            moved_[k] += corr_[k];
            total_[k] += corr_[k];
        }
        return rel_max;
    }

    void wrap_all() {
        for (std::size_t k = 0; k < n_; ++k) {
            double* x = &pos_[3 * k];
            int32_t* im = &image_[3 * k];
            if (box_.periodic_y()) {
                const double Ly = box_.L[1];
                const double ny = std::floor(x[1] / Ly + 0.5);
                if (ny != 0.0) {
                    x[1] -= ny * Ly;
                    x[0] -= ny * box_.x_offset;
                    im[1] += static_cast<int32_t>(ny);
                }
            }
            for (int c : {0, 2}) {
                const double L = box_.L[c];
                const double nc = std::floor(x[c] / L + 0.5);
                if (nc != 0.0) {
                    x[c] -= nc * L;
                    im[c] += static_cast<int32_t>(nc);
                }
            }
        }
    }

    void maybe_rebuild() {
        if (!stale_) {
            double m2 = 0.0;
            for (std::size_t k = 0; k < n_; ++k) {
                const double* d = &moved_[3 * k];
                m2 = std::max(m2, d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            }
            if (2.0 * std::sqrt(m2) + budget_ < skin_)
                return;
        }
        NeighborParams p;
        p.range = 0.0;
        p.skin = skin_;
        pairs_ = build_pairs(pos_.data(), radius_.data(), n_, box_, p);
        std::fill(moved_.begin(), moved_.end(), 0.0);
        budget_ = 0.0;
        stale_ = false;
        ++acc_.rebuilds;
    }

    std::size_t n_;
    Box box_;
    double skin_;
    std::vector<double> pos_, radius_, zeta_;
    std::vector<int32_t> image_;
    std::vector<double> moved_, total_, corr_;
    PairList pairs_;
    double a_max_ = 0.0;
    double budget_ = 0.0;
    double strain_ = 0.0;
    bool stale_ = true;
    bool walls_ = false, implicit_ = true;
    double y_bottom_ = 0.0, y_top_ = 0.0;
    WallLJParams wall_;
    int max_sweeps_ = 1;
    double tolerance_ = 0.0;
    BrownianAccumulators acc_;
};

} // namespace confsusp
