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
//
// Exchange with a reservoir (set_reservoir, exchange): grand-canonical insertion and
// deletion attempts between steps, with the Metropolis rule of core/grand_canonical.hpp,
// the hard-sphere overlap test (contact distance a_i + a_j) and the Boltzmann factor of
// the wall energy. The particle arrays grow and shrink (a deletion moves the last
// particle into the freed slot); every particle keeps a tag, unique over the run, so that
// drivers can follow it across exchanges.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "box.hpp"
#include "core/brownian_physics.hpp"
#include "core/contact.hpp"
#include "core/grand_canonical.hpp"
#include "core/vec3.hpp"
#include "core/wall.hpp"
#include "exchange_grid.hpp"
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
    double n_sum = 0.0;         // sum over steps of N
    double density_sum = 0.0;   // sum over steps of N / V
    double phi_sum = 0.0;       // sum over steps of the volume fraction (solid volume / V)
    long insert_attempts = 0, insert_accepted = 0; // grand-canonical moves
    long delete_attempts = 0, delete_accepted = 0;
};

// A species the reservoir exchanges: radius, drag of an inserted sphere, activity z.
struct ReservoirSpecies {
    double radius = 1.0;
    double zeta = 1.0;
    double activity = 0.0;
};

class BrownianEngine {
  public:
    BrownianEngine(const double* pos, const double* radius, const double* zeta, std::size_t n,
                   const Box& box, double skin)
        : n_(n), box_(box), skin_(skin), pos_(pos, pos + 3 * n), radius_(radius, radius + n),
          zeta_(zeta, zeta + n), image_(3 * n, 0), moved_(3 * n, 0.0), total_(3 * n, 0.0),
          corr_(3 * n, 0.0), tag_(n) {
        for (std::size_t k = 0; k < n; ++k)
            tag_[k] = static_cast<int64_t>(k);
        next_tag_ = static_cast<int64_t>(n);
        particles_changed();
        wrap_all();
    }

    // --- configuration -----------------------------------------------------------
    std::size_t size() const { return n_; }
    const std::vector<double>& positions() const { return pos_; }
    const std::vector<int32_t>& images() const { return image_; }
    const std::vector<double>& total_displacement() const { return total_; }
    const std::vector<double>& radii() const { return radius_; }
    const std::vector<double>& drag() const { return zeta_; }
    const std::vector<int64_t>& tags() const { return tag_; }
    int64_t next_tag() const { return next_tag_; }
    double solid_volume() const { return solid_; }
    const Box& box() const { return box_; }
    std::size_t n_pairs() const { return pairs_.i.size(); }

    void set_positions(const double* pos) {
        std::copy(pos, pos + 3 * n_, pos_.begin());
        wrap_all();
        stale_ = true;
        grid_valid_ = false;
    }

    // Replace the whole particle set (a checkpoint of a run whose N changed): positions,
    // radii, drags, tags and the next tag to hand out; images and displacements start at 0.
    void set_particles(const double* pos, const double* radius, const double* zeta,
                       const int64_t* tags, std::size_t n, int64_t next_tag) {
        n_ = n;
        pos_.assign(pos, pos + 3 * n);
        radius_.assign(radius, radius + n);
        zeta_.assign(zeta, zeta + n);
        tag_.assign(tags, tags + n);
        next_tag_ = next_tag;
        image_.assign(3 * n, 0);
        moved_.assign(3 * n, 0.0);
        total_.assign(3 * n, 0.0);
        corr_.assign(3 * n, 0.0);
        particles_changed();
        wrap_all();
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
        grid_valid_ = false;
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
        grid_valid_ = false;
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
        acc_.n_sum += static_cast<double>(n_);
        acc_.density_sum += static_cast<double>(n_) / V;
        acc_.phi_sum += solid_ / V;
        grid_valid_ = false;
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

    // --- exchange with a reservoir (core/grand_canonical.hpp) ---------------------
    // species: the exchanged species (activity z_s >= 0 each, one positive); kT: the
    // energy unit of the wall potential. An existing sphere whose radius matches no
    // species with z_s > 0 is never deleted.
    void set_reservoir(const std::vector<ReservoirSpecies>& species, double kT) {
        if (!(kT > 0.0))
            throw std::invalid_argument("kT: must be positive");
        double total = 0.0;
        for (const auto& sp : species) {
            if (!(sp.radius > 0.0) || !(sp.zeta > 0.0) || !(sp.activity >= 0.0) ||
                !std::isfinite(sp.activity))
                throw std::invalid_argument(
                    "reservoir: radii and drags must be positive, activities finite and >= 0");
            total += sp.activity;
        }
        if (!species.empty() && !(total > 0.0))
            throw std::invalid_argument("reservoir: at least one activity must be positive");
        species_ = species;
        z_total_ = total;
        beta_ = 1.0 / kT;
        grid_valid_ = false;
    }

    bool has_reservoir() const { return !species_.empty(); }

    // y range of trial insertions: the gap between the walls, or the periodic box.
    double y_low() const { return walls_ ? y_bottom_ : -0.5 * box_.L[1]; }
    double y_high() const { return walls_ ? y_top_ : 0.5 * box_.L[1]; }

    // Wall energy over kT of a centre at height y (0 without walls; +inf on or beyond a
    // wall plane).
    double beta_wall_energy(double y) const {
        if (!walls_)
            return 0.0;
        const double rb = y - y_bottom_, rt = y_top_ - y;
        if (!(rb > 0.0) || !(rt > 0.0))
            return std::numeric_limits<double>::infinity();
        return beta_ * (wall_energy(wall_, rb) + wall_energy(wall_, rt));
    }

    // Acceptance probability of inserting a sphere of species s at x (0 if it overlaps).
    double insertion_acceptance(const double* x, std::size_t s) {
        check_reservoir();
        if (s >= species_.size())
            throw std::invalid_argument("species: index out of range");
        ensure_grid();
        if (grid_.overlaps(x, species_[s].radius, pos_.data(), radius_.data()))
            return 0.0;
        return gc_insert_acceptance(z_total_, volume(), n_, beta_wall_energy(x[1]));
    }

    // Acceptance probability of deleting particle k.
    double deletion_acceptance(std::size_t k) const {
        check_reservoir();
        if (k >= n_)
            throw std::invalid_argument("particle: index out of range");
        if (!exchangeable(radius_[k]))
            return 0.0;
        return gc_delete_acceptance(z_total_, volume(), n_, -beta_wall_energy(pos_[3 * k + 1]));
    }

    // Insert a sphere of species s at x (no test): it becomes the last particle.
    void insert(const double* x, std::size_t s) {
        check_reservoir();
        if (s >= species_.size())
            throw std::invalid_argument("species: index out of range");
        ensure_grid();
        const ReservoirSpecies& sp = species_[s];
        for (int c = 0; c < 3; ++c)
            pos_.push_back(x[c]);
        radius_.push_back(sp.radius);
        zeta_.push_back(sp.zeta);
        tag_.push_back(next_tag_++);
        for (int c = 0; c < 3; ++c) {
            image_.push_back(0);
            moved_.push_back(0.0);
            total_.push_back(0.0);
            corr_.push_back(0.0);
        }
        ++n_;
        wrap_one(n_ - 1);
        grid_.add(static_cast<int32_t>(n_ - 1), &pos_[3 * (n_ - 1)]);
        solid_ += sphere_volume(sp.radius);
        a_max_ = std::max(a_max_, sp.radius);
        stale_ = true;
    }

    // Delete particle k: the last particle takes its slot (and keeps its tag).
    void remove(std::size_t k) {
        if (k >= n_)
            throw std::invalid_argument("particle: index out of range");
        ensure_grid();
        const std::size_t last = n_ - 1;
        solid_ -= sphere_volume(radius_[k]);
        grid_.remove(static_cast<int32_t>(k));
        if (k != last) {
            grid_.relabel(static_cast<int32_t>(last), static_cast<int32_t>(k));
            for (int c = 0; c < 3; ++c) {
                pos_[3 * k + c] = pos_[3 * last + c];
                image_[3 * k + c] = image_[3 * last + c];
                moved_[3 * k + c] = moved_[3 * last + c];
                total_[3 * k + c] = total_[3 * last + c];
            }
            radius_[k] = radius_[last];
            zeta_[k] = zeta_[last];
            tag_[k] = tag_[last];
        }
        pos_.resize(3 * last);
        image_.resize(3 * last);
        moved_.resize(3 * last);
        total_.resize(3 * last);
        corr_.resize(3 * last);
        radius_.resize(last);
        zeta_.resize(last);
        tag_.resize(last);
        n_ = last;
        stale_ = true;
    }

    // `attempts` insertion/deletion attempts from the uniform deviates u (6 per attempt,
    // in [0, 1)): u0 < 1/2 an insertion (species by u4 in proportion to the activities,
    // position (u1, u2, u3) uniform in the reachable volume), else a deletion of particle
    // floor(u1 N); accepted when u5 < the acceptance probability. Returns the number of
    // accepted moves.
    long exchange(const double* u, std::size_t attempts) {
        check_reservoir();
        ensure_grid();
        const double Lx = box_.L[0], Lz = box_.L[2], lo = y_low(), hi = y_high();
        long accepted = 0;
        for (std::size_t q = 0; q < attempts; ++q) {
            const double* w = u + 6 * q;
            if (w[0] < 0.5) {
                ++acc_.insert_attempts;
                std::size_t s = 0;
                double cum = species_[0].activity;
                while (s + 1 < species_.size() && w[4] * z_total_ >= cum)
                    cum += species_[++s].activity;
                const double x[3] = {(w[1] - 0.5) * Lx, lo + w[2] * (hi - lo), (w[3] - 0.5) * Lz};
                if (w[5] < insertion_acceptance(x, s)) {
                    insert(x, s);
                    ++acc_.insert_accepted;
                    ++accepted;
                }
            } else {
                ++acc_.delete_attempts;
                if (n_ == 0)
                    continue;
                const std::size_t k =
                    std::min(n_ - 1, static_cast<std::size_t>(w[1] * static_cast<double>(n_)));
                if (w[5] < deletion_acceptance(k)) {
                    remove(k);
                    ++acc_.delete_accepted;
                    ++accepted;
                }
            }
        }
        if (accepted)
            particles_changed();
        return accepted;
    }

  private:
    static double sphere_volume(double a) { return 4.0 / 3.0 * kPi * a * a * a; }

    void check_reservoir() const {
        if (species_.empty())
            throw std::invalid_argument("reservoir: not set (set_reservoir)");
        if (box_.kind == BoxKind::Slab && !walls_)
            throw std::invalid_argument("reservoir: a slab needs its walls for the exchange");
    }

    bool exchangeable(double radius) const {
        for (const auto& sp : species_)
            if (sp.radius == radius && sp.activity > 0.0)
                return true;
        return false;
    }

    // After the particle set changed: largest radius, solid volume, pair list, grid.
    void particles_changed() {
        a_max_ = 0.0;
        solid_ = 0.0;
        for (std::size_t k = 0; k < n_; ++k) {
            a_max_ = std::max(a_max_, radius_[k]);
            solid_ += sphere_volume(radius_[k]);
        }
        stale_ = true;
        grid_valid_ = false;
    }

    void ensure_grid() {
        if (grid_valid_)
            return;
        double a = a_max_;
        for (const auto& sp : species_)
            a = std::max(a, sp.radius);
        grid_.build(pos_.data(), n_, box_, y_low(), y_high(), 2.0 * a);
        grid_valid_ = true;
    }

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
        for (std::size_t k = 0; k < n_; ++k)
            wrap_one(k);
    }

    void wrap_one(std::size_t k) {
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
    std::vector<int64_t> tag_;
    int64_t next_tag_ = 0;
    double solid_ = 0.0;
    std::vector<ReservoirSpecies> species_;
    double z_total_ = 0.0, beta_ = 1.0;
    ExchangeGrid grid_;
    bool grid_valid_ = false;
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
