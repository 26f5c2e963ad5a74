// nanobind bindings of the embedded engine: thin wrappers around plugin_src/core and
// the force loops in this folder. Argument checking with named messages happens in
// the Python layer (hoomd_confsusp/_validate.py); the checks here are the last line
// of defence that keeps bad input from crashing the interpreter.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include "checks.hpp"
#include "core/contact.hpp"
#include "core/lubrication.hpp"
#include "core/pair_physics.hpp"
#include "core/parallel.hpp"
#include "core/two_sphere.hpp"
#include "core/wall.hpp"
#include "forces.hpp"
#include "linalg.hpp"
#include "neighbor.hpp"
#include "wall_forces.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace confsusp;

using namespace confsusp::bindings;

// Further groups of bindings live in their own files (one per engine part).
void register_brownian(nb::module_& m);
void register_dynamics(nb::module_& m);
void register_stokesian(nb::module_& m);

namespace {

void check_pairs(const Index1& pi, const Index1& pj, std::size_t n) {
    if (pi.shape(0) != pj.shape(0))
        throw std::invalid_argument("pairs: i and j must have the same length");
    for (std::size_t k = 0; k < pi.shape(0); ++k)
        if (pi.data()[k] < 0 || pj.data()[k] < 0 || static_cast<std::size_t>(pi.data()[k]) >= n ||
            static_cast<std::size_t>(pj.data()[k]) >= n)
            throw std::invalid_argument("pairs: index out of range");
}

// Each mobile particle has a row block of its own: entries -1 (prescribed) or distinct
// values in [0, n).
void check_mobile_index(const Index1& index) {
    const std::size_t n = index.shape(0);
    std::vector<char> used(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
        const int32_t b = index.data()[k];
        if (b < -1 || b >= static_cast<int32_t>(n) || (b >= 0 && used[b]++))
            throw std::invalid_argument("mobile_index: entries must be -1 or distinct row blocks "
                                        "in [0, n)");
    }
}

// The row pointers of a square CSR matrix of n rows, checked so that every row's entries
// lie within data (the column indices are checked where they are used).
template <class Data>
void check_csr(const Index1& indptr, const Index1& indices, const Data& data, std::size_t n) {
    if (indptr.shape(0) != n + 1 || indices.shape(0) != data.shape(0))
        throw std::invalid_argument("csr: indptr must have n + 1 entries and indices as many as "
                                    "data");
    const int32_t* p = indptr.data();
    if (p[0] != 0 || static_cast<std::size_t>(p[n]) != indices.shape(0))
        throw std::invalid_argument("csr: indptr must run from 0 to the number of entries");
    for (std::size_t r = 0; r < n; ++r)
        if (p[r + 1] < p[r])
            throw std::invalid_argument("csr: indptr must not decrease");
}

// A checked CSR matrix (check_csr) of 6 rows per sphere: its number of 6x6 blocks.
template <class Data>
std::size_t check_block_csr(const Index1& indptr, const Index1& indices, const Data& data,
                            const char* who) {
    const std::size_t n = indptr.shape(0) > 0 ? indptr.shape(0) - 1 : 0;
    check_csr(indptr, indices, data, n);
    if (n % 6 != 0)
        throw std::invalid_argument(std::string(who) + ": rows must come in blocks of 6");
    return n / 6;
}

LubricationParams make_lub(double viscosity, double h_min, double h_max, int gap_scale, int form,
                           bool overlaps) {
    if (gap_scale != 0 && gap_scale != 1)
        throw std::invalid_argument("lubrication: gap_scale must be 0 (reduced) or 1 (mean)");
    if (form < 0 || form > 2)
        throw std::invalid_argument("lubrication: form must be 0 (jeffrey_onishi), 1 "
                                    "(leading_order) or 2 (leading_singular)");
    return {viscosity, h_min, h_max, static_cast<GapScale>(gap_scale),
            static_cast<LubricationForm>(form), overlaps};
}

ContactParams make_contact(int law, double stiffness) {
    if (law != 0 && law != 1)
        throw std::invalid_argument("contact: law must be 0 (hookean) or 1 (hertzian)");
    return {static_cast<ContactLaw>(law), stiffness};
}

} // namespace

NB_MODULE(_core, m) {
    m.doc() = "Compiled physics core of hoomd_confsusp (use the Python modules, not this).";
    register_brownian(m);
    register_dynamics(m);
    register_stokesian(m);

    m.def("two_sphere_singular",
          [](double lam, double xi) {
              namespace ts = two_sphere;
              return std::make_tuple(ts::xa11(lam, xi), ts::ya11(lam, xi), ts::yb11(lam, xi),
                                     ts::yc11(lam, xi), ts::yc12(lam, xi));
          },
          "lam"_a, "xi"_a,
          "Singular parts (XA11, YA11, YB11, YC11, YC12) in the a1 scaling of the reference table.");

    m.def("pair_resistance",
          [](double a_i, double a_j, double h_eff) {
              const PairResistance r = pair_resistance(a_i, a_j, h_eff);
              return std::make_tuple(r.squeeze, r.shear, r.coupling, r.pump);
          },
          "a_i"_a, "a_j"_a, "h_eff"_a);

    m.def("pair_lubrication",
          [](Array1 r_ij, double a_i, double a_j, Array1 v_i, Array1 v_j, Array1 w_i, Array1 w_j,
             double viscosity, double h_min, double h_max, int gap_scale,
             int form, bool overlaps) {
              auto V = [](const Array1& a) { return Vec3{a(0), a(1), a(2)}; };
              const LubricationParams lub = make_lub(viscosity, h_min, h_max, gap_scale, form, overlaps);
              const PairGeometry g = lubrication_geometry(V(r_ij), a_i, a_j, lub);
              std::vector<double> out(9, 0.0), blocks(4 * 36, 0.0);
              double diss = 0.0;
              if (g.active) {
                  const PairResistance R = pair_resistance(lub, a_i, a_j, g.h_eff);
                  const PairForceTorque ft =
                      lubrication_force(g, R, viscosity, V(v_i), V(v_j), V(w_i), V(w_j));
                  const Vec3 f[3] = {ft.force_i, ft.torque_i, ft.torque_j};
                  for (int k = 0; k < 3; ++k) {
                      out[3 * k] = f[k].x;
                      out[3 * k + 1] = f[k].y;
                      out[3 * k + 2] = f[k].z;
                  }
                  diss = ft.dissipation;
                  pair_resistance_blocks(g, pair_blocks(g, R), viscosity, &blocks[0],
                                         &blocks[36], &blocks[72], &blocks[108]);
              }
              return std::make_tuple(g.active, to_numpy(std::move(out), {3, 3}), diss,
                                     to_numpy(std::move(blocks), {4, 6, 6}));
          },
          "r_ij"_a, "a_i"_a, "a_j"_a, "v_i"_a, "v_j"_a, "w_i"_a, "w_j"_a, "viscosity"_a,
          "h_min"_a, "h_max"_a, "gap_scale"_a, "form"_a, "overlaps"_a);

    m.def("contact_force",
          [](int law, double stiffness, double delta, double a_ij) {
              const ContactParams p = make_contact(law, stiffness);
              return std::make_tuple(contact_force_magnitude(p, delta, a_ij),
                                     contact_energy(p, delta, a_ij));
          },
          "law"_a, "stiffness"_a, "delta"_a, "a_ij"_a);

    m.def("wall_lj",
          [](double epsilon, double sigma, double alpha, double r_cut, double r) {
              const WallLJParams p{epsilon, sigma, alpha, r_cut};
              return std::make_tuple(wall_force(p, r), wall_energy(p, r));
          },
          "epsilon"_a, "sigma"_a, "alpha"_a, "r_cut"_a, "r"_a);

    m.def("heyes_melrose",
          [](double delta, double zeta_i, double zeta_j, double dt) {
              const HeyesMelrose hm = heyes_melrose(delta, zeta_i, zeta_j, dt);
              return std::make_tuple(hm.force, hm.displacement_i, hm.displacement_j);
          },
          "delta"_a, "zeta_i"_a, "zeta_j"_a, "dt"_a);

    m.def("neighbor_pairs",
          [](Array2 pos, Array1 radii, int kind, double Lx, double Ly, double Lz, double x_offset,
             double range, int gap_scale, double skin) {
              const std::size_t n = check_radii(radii);
              check_rows(pos, n, "positions");
              const Box box = make_box(kind, Lx, Ly, Lz, x_offset, 0.0);
              NeighborParams p{range, static_cast<GapScale>(gap_scale), skin};
              PairList pl;
              {
                  nb::gil_scoped_release release;
                  pl = build_pairs(pos.data(), radii.data(), n, box, p, num_threads());
              }
              const size_t np = pl.i.size();
              return std::make_tuple(to_numpy(std::move(pl.i), {np}),
                                     to_numpy(std::move(pl.j), {np}));
          },
          "positions"_a, "radii"_a, "kind"_a, "Lx"_a, "Ly"_a, "Lz"_a, "x_offset"_a, "range"_a,
          "gap_scale"_a, "skin"_a);

    m.def("pair_forces",
          [](Array2 pos, Array2 vel, Array2 omega, Array1 radii, int kind, double Lx, double Ly,
             double Lz, double x_offset, double velocity_jump, Index1 pi, Index1 pj,
             double viscosity, double h_min, double h_max, int gap_scale,
             int form, bool overlaps, int law,
             double stiffness, bool with_lubrication) {
              const std::size_t n = check_radii(radii);
              check_rows(pos, n, "positions");
              check_rows(vel, n, "velocities");
              check_rows(omega, n, "angular_velocities");
              check_pairs(pi, pj, n);
              const Box box = make_box(kind, Lx, Ly, Lz, x_offset, velocity_jump);
              const LubricationParams lub = make_lub(viscosity, h_min, h_max, gap_scale, form, overlaps);
              const ContactParams con = make_contact(law, stiffness);
              std::vector<double> fh(3 * n, 0.0), fc(3 * n, 0.0), tq(3 * n, 0.0);
              ForceTotals t;
              {
                  nb::gil_scoped_release release;
                  t = compute_pair_forces(pos.data(), vel.data(), omega.data(), radii.data(), box,
                                          pi.data(), pj.data(), pi.shape(0), lub, con,
                                          with_lubrication, fh.data(), fc.data(), tq.data(), n,
                                          num_threads());
              }
              std::vector<double> wh(t.virial_hydro.m, t.virial_hydro.m + 9);
              std::vector<double> wc(t.virial_contact.m, t.virial_contact.m + 9);
              nb::dict out;
              out["force_hydro"] = to_numpy(std::move(fh), {n, 3});
              out["force_contact"] = to_numpy(std::move(fc), {n, 3});
              out["torque"] = to_numpy(std::move(tq), {n, 3});
              out["virial_hydro"] = to_numpy(std::move(wh), {3, 3});
              out["virial_contact"] = to_numpy(std::move(wc), {3, 3});
              out["n_lubricated"] = t.n_lubricated;
              out["n_contacts"] = t.n_contacts;
              out["overlap_sum"] = t.overlap_sum;
              out["overlap_max"] = t.overlap_max;
              return out;
          },
          "positions"_a, "velocities"_a, "angular_velocities"_a, "radii"_a, "kind"_a, "Lx"_a,
          "Ly"_a, "Lz"_a, "x_offset"_a, "velocity_jump"_a, "pair_i"_a, "pair_j"_a, "viscosity"_a,
          "h_min"_a, "h_max"_a, "gap_scale"_a, "form"_a, "overlaps"_a, "law"_a, "stiffness"_a, "with_lubrication"_a);

    m.def(
        "lattice_wall_forces",
        [](Array2 pos, Array2 vel, Array2 omega, Array1 radii, int kind, double Lx, double Ly,
           double Lz, double x_offset, double velocity_jump, Array1 lattice, double u,
           Array1 v_wall, double viscosity, double h_min, double h_max, int gap_scale, int form,
           bool overlaps, int law, double stiffness, bool with_lubrication) {
            const std::size_t n = check_radii(radii);
            check_rows(pos, n, "positions");
            check_rows(vel, n, "velocities");
            check_rows(omega, n, "angular_velocities");
            if (lattice.shape(0) != 7 || v_wall.shape(0) != 3)
                throw std::invalid_argument("lattice: expected (y, radius, spacing_x, spacing_z, "
                                            "row_shift, nx, nz); v_wall: 3 entries");
            const double* L = lattice.data();
            bool finite = std::isfinite(u);
            for (int k = 0; k < 7; ++k)
                finite = finite && std::isfinite(L[k]);
            for (int k = 0; k < 3; ++k)
                finite = finite && std::isfinite(v_wall.data()[k]);
            // (checked before the casts: a NaN or huge count would make them undefined)
            if (!finite || !(L[1] > 0.0) || !(L[2] > 0.0) || !(L[3] > 0.0) || !(L[5] >= 1.0) ||
                !(L[6] >= 1.0) || L[5] > 1e9 || L[6] > 1e9)
                throw std::invalid_argument("lattice: radius and spacings must be positive, "
                                            "nx and nz between 1 and 1e9, every entry, u and "
                                            "v_wall finite");
            LatticeWall wall;
            wall.y = L[0], wall.radius = L[1], wall.spacing_x = L[2], wall.spacing_z = L[3];
            wall.row_shift = L[4], wall.nx = static_cast<long>(L[5]),
            wall.nz = static_cast<long>(L[6]);
            const Box box = make_box(kind, Lx, Ly, Lz, x_offset, velocity_jump);
            const LubricationParams lub = make_lub(viscosity, h_min, h_max, gap_scale, form, overlaps);
            const ContactParams con = make_contact(law, stiffness);
            const Vec3 vw{v_wall.data()[0], v_wall.data()[1], v_wall.data()[2]};
            std::vector<double> fh(3 * n, 0.0), fc(3 * n, 0.0), tq(3 * n, 0.0);
            LatticeWallTotals t;
            {
                nb::gil_scoped_release release;
                t = lattice_wall_forces(wall, u, vw, box, n, pos.data(), vel.data(), omega.data(),
                                        radii.data(), lub, con, with_lubrication, fh.data(),
                                        fc.data(), tq.data());
            }
            nb::dict out;
            out["force_hydro"] = to_numpy(std::move(fh), {n, 3});
            out["force_contact"] = to_numpy(std::move(fc), {n, 3});
            out["torque"] = to_numpy(std::move(tq), {n, 3});
            out["virial_hydro"] = to_numpy(
                std::vector<double>(t.pairs.virial_hydro.m, t.pairs.virial_hydro.m + 9), {3, 3});
            out["virial_contact"] = to_numpy(
                std::vector<double>(t.pairs.virial_contact.m, t.pairs.virial_contact.m + 9),
                {3, 3});
            out["n_lubricated"] = t.pairs.n_lubricated;
            out["n_contacts"] = t.pairs.n_contacts;
            out["overlap_sum"] = t.pairs.overlap_sum;
            out["overlap_max"] = t.pairs.overlap_max;
            out["wall_force"] = to_numpy(
                std::vector<double>{t.wall_force.x, t.wall_force.y, t.wall_force.z}, {3});
            out["wall_contact_y"] = t.wall_contact_y;
            return out;
        },
        "positions"_a, "velocities"_a, "angular_velocities"_a, "radii"_a, "kind"_a, "Lx"_a,
        "Ly"_a, "Lz"_a, "x_offset"_a, "velocity_jump"_a, "lattice"_a, "u"_a, "v_wall"_a,
        "viscosity"_a, "h_min"_a, "h_max"_a, "gap_scale"_a, "form"_a, "overlaps"_a, "law"_a,
        "stiffness"_a, "with_lubrication"_a,
        "Forces, torques, virials and counts of one lattice wall's particles on the spheres.");

    m.def("resistance_csr",
          [](Array2 pos, Array1 radii, int kind, double Lx, double Ly, double Lz, double x_offset,
             Index1 pi, Index1 pj, double viscosity, double h_min, double h_max, int gap_scale,
             int form, bool overlaps,
             Index1 mobile_index, double self_drag, bool squeeze_network) {
              const std::size_t n = check_radii(radii);
              check_rows(pos, n, "positions");
              check_pairs(pi, pj, n);
              if (mobile_index.shape(0) != n)
                  throw std::invalid_argument("mobile_index: expected one entry per particle");
              check_mobile_index(mobile_index);
              const Box box = make_box(kind, Lx, Ly, Lz, x_offset, 0.0);
              const LubricationParams lub = make_lub(viscosity, h_min, h_max, gap_scale, form, overlaps);
              CSRMatrix mat;
              std::vector<SqueezeCoupling> couplings;
              {
                  nb::gil_scoped_release release;
                  mat = assemble_resistance(pos.data(), radii.data(), box, pi.data(), pj.data(),
                                            pi.shape(0), lub, mobile_index.data(), n, self_drag,
                                            num_threads(), squeeze_network ? &couplings : nullptr);
              }
              const size_t nnz = mat.data.size(), np1 = mat.indptr.size();
              nb::tuple csr = nb::make_tuple(static_cast<int64_t>(mat.n),
                                             to_numpy(std::move(mat.indptr), {np1}),
                                             to_numpy(std::move(mat.indices), {nnz}),
                                             to_numpy(std::move(mat.data), {nnz}));
              if (!squeeze_network)
                  return csr;
              const std::size_t k = couplings.size();
              std::vector<int32_t> ci(k), cj(k);
              std::vector<double> cb(3 * k);
              for (std::size_t t = 0; t < k; ++t) {
                  ci[t] = couplings[t].i, cj[t] = couplings[t].j;
                  cb[3 * t] = couplings[t].b.x, cb[3 * t + 1] = couplings[t].b.y,
                  cb[3 * t + 2] = couplings[t].b.z;
              }
              return nb::make_tuple(csr[0], csr[1], csr[2], csr[3], to_numpy(std::move(ci), {k}),
                                    to_numpy(std::move(cj), {k}), to_numpy(std::move(cb), {k, 3}));
          },
          "positions"_a, "radii"_a, "kind"_a, "Lx"_a, "Ly"_a, "Lz"_a, "x_offset"_a, "pair_i"_a,
          "pair_j"_a, "viscosity"_a, "h_min"_a, "h_max"_a, "gap_scale"_a, "form"_a, "overlaps"_a, "mobile_index"_a,
          "self_drag"_a, "squeeze_network"_a = false,
          "(n, indptr, indices, data) of the mobile particles' resistance matrix; with\n"
          "squeeze_network also (coupling_i, coupling_j, coupling_b): the squeeze couplings\n"
          "-b b^T (b = sqrt(eta R_sq) n) between the block rows of mobile pairs, in pair order.");

    m.def(
        "set_num_threads",
        [](int n) {
            if (n < 1)
                throw std::invalid_argument("threads: must be at least 1");
            thread_setting().store(n);
        },
        "n"_a, "Threads of the compiled loops (use hoomd_confsusp.set_num_threads).");
    m.def("get_num_threads", [] { return num_threads(); });
    m.def(
        "reset_thread_pool", [] { reset_default_thread_pool(); },
        "Start a fresh worker pool (the child of a fork has none of its parent's threads).");

    m.def(
        "csr_matvec",
        [](Index1 indptr, Index1 indices, Array1 data, Array1 x) {
            const std::size_t n = indptr.shape(0) > 0 ? indptr.shape(0) - 1 : 0;
            check_csr(indptr, indices, data, n);
            if (x.shape(0) != n)
                throw std::invalid_argument("x: expected one entry per row");
            std::vector<double> y(n);
            bool ok = true;
            {
                nb::gil_scoped_release release;
                ok = csr_matvec(n, indptr.data(), indices.data(), data.data(), x.data(), y.data(),
                                num_threads());
            }
            if (!ok)
                throw std::invalid_argument("csr: column index out of range");
            return to_numpy(std::move(y), {n});
        },
        "indptr"_a, "indices"_a, "data"_a, "x"_a,
        "y = A x for a square CSR matrix (int32 indices), on threads.");

    m.def(
        "block_jacobi_inverse",
        [](Index1 indptr, Index1 indices, Array1 data) {
            const std::size_t nb_ = check_block_csr(indptr, indices, data, "block_jacobi_inverse");
            std::vector<double> inv;
            {
                nb::gil_scoped_release release;
                inv = block_jacobi_inverse(nb_, indptr.data(), indices.data(), data.data(),
                                           num_threads());
            }
            return to_numpy(std::move(inv), {nb_, 6, 6});
        },
        "indptr"_a, "indices"_a, "data"_a,
        "Inverses (n/6, 6, 6) of the 6x6 diagonal blocks of a CSR matrix, on threads.");

    m.def(
        "csr_diagonal_blocks",
        [](Index1 indptr, Index1 indices, Array1 data) {
            const std::size_t nb_ = check_block_csr(indptr, indices, data, "csr_diagonal_blocks");
            std::vector<double> blocks(36 * nb_);
            for (std::size_t b = 0; b < nb_; ++b)
                diagonal_blocks(indptr.data(), indices.data(), data.data(), b, &blocks[36 * b]);
            return to_numpy(std::move(blocks), {nb_, 6, 6});
        },
        "indptr"_a, "indices"_a, "data"_a,
        "The 6x6 diagonal blocks (n/6, 6, 6) of a CSR matrix (int32 indices).");

    m.def(
        "csr_add_diagonal_blocks",
        [](Index1 indptr, Index1 indices, nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu> data,
           nb::ndarray<const double, nb::ndim<3>, nb::c_contig, nb::device::cpu> blocks) {
            const std::size_t nb_ =
                check_block_csr(indptr, indices, data, "csr_add_diagonal_blocks");
            if (blocks.shape(0) != nb_ || blocks.shape(1) != 6 || blocks.shape(2) != 6)
                throw std::invalid_argument(
                    "csr_add_diagonal_blocks: expected 6 n rows and blocks of shape (n, 6, 6)");
            if (!csr_add_diagonal_blocks(nb_, indptr.data(), indices.data(), data.data(),
                                         blocks.data()))
                throw std::invalid_argument(
                    "csr_add_diagonal_blocks: the matrix does not store every diagonal block");
        },
        "indptr"_a, "indices"_a, "data"_a, "blocks"_a,
        "data += blocks on the 6x6 diagonal blocks of a CSR matrix, in place.");

    m.def(
        "squeeze_network_cg",
        [](Index1 indptr, Index1 indices, Array1 data, Index1 coupling_i, Index1 coupling_j,
           Array2 coupling_b, Array1 b, Array1 x0, double rtol, int max_iter,
           double inner_rtol) {
            const std::size_t blocks = check_block_csr(indptr, indices, data, "squeeze_network_cg");
            const std::size_t n = 6 * blocks;
            for (std::size_t q = 0; q < indices.shape(0); ++q)
                if (indices.data()[q] < 0 || static_cast<std::size_t>(indices.data()[q]) >= n)
                    throw std::invalid_argument("csr: column index out of range");
            if (b.shape(0) != n || x0.shape(0) != n)
                throw std::invalid_argument("squeeze_network_cg: b and x0: one entry per row");
            const std::size_t k = coupling_i.shape(0);
            if (coupling_j.shape(0) != k || coupling_b.shape(0) != k || coupling_b.shape(1) != 3)
                throw std::invalid_argument(
                    "squeeze_network_cg: coupling_i (K,), coupling_j (K,), coupling_b (K, 3)");
            std::vector<SqueezeCoupling> couplings(k);
            for (std::size_t t = 0; t < k; ++t) {
                const int32_t i = coupling_i.data()[t], j = coupling_j.data()[t];
                if (i < 0 || j < 0 || static_cast<std::size_t>(i) >= blocks ||
                    static_cast<std::size_t>(j) >= blocks || i == j)
                    throw std::invalid_argument("squeeze_network_cg: coupling index out of range");
                couplings[t] = {i, j, Vec3{coupling_b(t, 0), coupling_b(t, 1), coupling_b(t, 2)}};
            }
            std::vector<double> x(x0.data(), x0.data() + n);
            ConjugateGradientResult r;
            {
                nb::gil_scoped_release release;
                r = squeeze_network_cg(blocks, indptr.data(), indices.data(), data.data(),
                                       std::move(couplings), b.data(), x.data(), rtol, max_iter,
                                       num_threads(), inner_rtol);
            }
            return nb::make_tuple(to_numpy(std::move(x), {n}), r.iterations, r.residual,
                                  r.converged);
        },
        "indptr"_a, "indices"_a, "data"_a, "coupling_i"_a, "coupling_j"_a, "coupling_b"_a, "b"_a,
        "x0"_a, "rtol"_a, "max_iter"_a, "inner_rtol"_a = 0.1,
        "Solve A x = b (A SPD, 6 rows per sphere) by flexible CG preconditioned by the squeeze\n"
        "network (plugin_src/core/squeeze_network.hpp) from x0. Returns (x, iterations,\n"
        "residual |b - A x| / |b|, converged).");

    m.def(
        "block_jacobi_apply",
        [](nb::ndarray<const double, nb::ndim<3>, nb::c_contig, nb::device::cpu> inv, Array1 x) {
            const std::size_t nb_ = inv.shape(0);
            if (inv.shape(1) != 6 || inv.shape(2) != 6 || x.shape(0) != 6 * nb_)
                throw std::invalid_argument("block_jacobi_apply: expected (n, 6, 6) and 6 n");
            std::vector<double> y(6 * nb_);
            {
                nb::gil_scoped_release release;
                block_jacobi_apply(nb_, inv.data(), x.data(), y.data(), num_threads());
            }
            return to_numpy(std::move(y), {6 * nb_});
        },
        "inv"_a, "x"_a, "y_b = inv_b x_b for each block of six entries, on threads.");
}
