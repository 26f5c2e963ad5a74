// Bindings of the embedded engine's Brownian part (see module.cpp): the Heyes-Melrose
// hard-sphere engine of brownian.hpp and the implicit wall step of the core. Argument
// checks with named messages live in hoomd_confsusp/brownian; the checks here only keep
// bad input from crashing the interpreter.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>

#include "brownian.hpp"
#include "checks.hpp"
#include "core/brownian_physics.hpp"
#include "core/grand_canonical.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace confsusp;

namespace {

using confsusp::bindings::Array1;
using confsusp::bindings::Array2;
using confsusp::bindings::check_shape_n3;
using confsusp::bindings::make_box;
using IArray2 = nb::ndarray<const int32_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using TagArray = nb::ndarray<const int64_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

template <typename T>
nb::ndarray<nb::numpy, T> copy_out(const std::vector<T>& v, std::size_t n) {
    auto* heap = new std::vector<T>(v);
    nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    return nb::ndarray<nb::numpy, T>(heap->data(), {n, 3}, owner);
}

template <typename T>
nb::ndarray<nb::numpy, T> copy_out_1d(const std::vector<T>& v) {
    auto* heap = new std::vector<T>(v);
    nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    return nb::ndarray<nb::numpy, T>(heap->data(), {heap->size()}, owner);
}

void check_point(const Array1& x) {
    if (x.shape(0) != 3)
        throw std::invalid_argument("position: expected 3 coordinates");
    for (int c = 0; c < 3; ++c)
        if (!std::isfinite(x.data()[c]))
            throw std::invalid_argument("position: contains NaN or infinity");
}


BrownianEngine make_engine(Array2 pos, Array1 radius, Array1 zeta, int kind, double Lx, double Ly,
                           double Lz, double skin) {
    const std::size_t n = radius.shape(0);
    check_shape_n3(pos.shape(0), pos.shape(1), n, "positions");
    if (zeta.shape(0) != n)
        throw std::invalid_argument("drag: expected one entry per particle");
    for (std::size_t k = 0; k < n; ++k)
        if (!(radius.data()[k] > 0.0) || !(zeta.data()[k] > 0.0))
            throw std::invalid_argument("radii and drag coefficients must be positive");
    for (std::size_t k = 0; k < 3 * n; ++k)
        if (!std::isfinite(pos.data()[k]))
            throw std::invalid_argument("positions: contains NaN or infinity");
    if (!(Ly > 0.0) || !(skin > 0.0))
        throw std::invalid_argument("box: Ly and the skin must be positive");
    const Box b = make_box(kind, Lx, Ly, Lz, 0.0, 0.0);
    return BrownianEngine(pos.data(), radius.data(), zeta.data(), n, b, skin);
}

nb::dict accumulators_dict(const BrownianAccumulators& a) {
    nb::dict d;
    d["steps"] = a.steps;
    nb::list s;
    for (double v : a.stress_sum.m)
        s.append(v);
    d["stress_sum"] = s;
    d["inv_volume_sum"] = a.inv_volume_sum;
    d["wall_bottom_sum"] = a.wall_bottom_sum;
    d["wall_top_sum"] = a.wall_top_sum;
    d["overlaps"] = a.overlaps;
    d["overlap_sum"] = a.overlap_sum;
    d["overlap_max"] = a.overlap_max;
    d["overlap_max_abs"] = a.overlap_max_abs;
    d["sweeps"] = a.sweeps;
    d["sweeps_max"] = a.sweeps_max;
    d["unconverged_steps"] = a.unconverged_steps;
    d["wall_contacts"] = a.wall_contacts;
    d["wall_penetration_max"] = a.wall_penetration_max;
    d["rebuilds"] = a.rebuilds;
    d["n_sum"] = a.n_sum;
    d["density_sum"] = a.density_sum;
    d["phi_sum"] = a.phi_sum;
    d["insert_attempts"] = a.insert_attempts;
    d["insert_accepted"] = a.insert_accepted;
    d["delete_attempts"] = a.delete_attempts;
    d["delete_accepted"] = a.delete_accepted;
    return d;
}

} // namespace

void register_brownian(nb::module_& m) {
    nb::class_<BrownianEngine>(m, "BrownianEngine",
                               "Heyes-Melrose hard-sphere Brownian dynamics (use "
                               "hoomd_confsusp.brownian, not this).")
        .def("__init__",
             [](BrownianEngine* self, Array2 pos, Array1 radius, Array1 zeta, int kind, double Lx,
                double Ly, double Lz, double skin) {
                 new (self) BrownianEngine(make_engine(pos, radius, zeta, kind, Lx, Ly, Lz, skin));
             },
             "positions"_a, "radii"_a, "drag"_a, "kind"_a, "Lx"_a, "Ly"_a, "Lz"_a, "skin"_a)
        .def_prop_ro("n", &BrownianEngine::size)
        .def_prop_ro("n_pairs", &BrownianEngine::n_pairs)
        .def_prop_ro("volume", &BrownianEngine::volume)
        .def_prop_ro("lengths",
                     [](const BrownianEngine& e) {
                         return std::make_tuple(e.box().L[0], e.box().L[1], e.box().L[2]);
                     })
        .def_prop_ro("x_offset", [](const BrownianEngine& e) { return e.box().x_offset; })
        .def("positions",
             [](const BrownianEngine& e) { return copy_out(e.positions(), e.size()); })
        .def("images", [](const BrownianEngine& e) { return copy_out(e.images(), e.size()); })
        .def("total_displacement",
             [](const BrownianEngine& e) { return copy_out(e.total_displacement(), e.size()); })
        .def("radii", [](const BrownianEngine& e) { return copy_out_1d(e.radii()); })
        .def("drag", [](const BrownianEngine& e) { return copy_out_1d(e.drag()); })
        .def("tags", [](const BrownianEngine& e) { return copy_out_1d(e.tags()); })
        .def_prop_ro("next_tag", &BrownianEngine::next_tag)
        .def_prop_ro("solid_volume", &BrownianEngine::solid_volume)
        .def("set_particles",
             [](BrownianEngine& e, Array2 pos, Array1 radius, Array1 zeta, TagArray tags,
                int64_t next_tag) {
                 const std::size_t n = radius.shape(0);
                 check_shape_n3(pos.shape(0), pos.shape(1), n, "positions");
                 if (zeta.shape(0) != n || tags.shape(0) != n)
                     throw std::invalid_argument("set_particles: one radius, drag and tag per "
                                                 "particle");
                 for (std::size_t k = 0; k < n; ++k)
                     if (!(radius.data()[k] > 0.0) || !(zeta.data()[k] > 0.0))
                         throw std::invalid_argument("radii and drag coefficients must be positive");
                 e.set_particles(pos.data(), radius.data(), zeta.data(), tags.data(), n, next_tag);
             },
             "positions"_a, "radii"_a, "drag"_a, "tags"_a, "next_tag"_a)
        .def("set_reservoir",
             [](BrownianEngine& e, Array1 radius, Array1 zeta, Array1 activity, double kT) {
                 const std::size_t m = radius.shape(0);
                 if (zeta.shape(0) != m || activity.shape(0) != m)
                     throw std::invalid_argument("reservoir: one radius, drag and activity per "
                                                 "species");
                 std::vector<ReservoirSpecies> sp(m);
                 for (std::size_t s = 0; s < m; ++s)
                     sp[s] = {radius.data()[s], zeta.data()[s], activity.data()[s]};
                 e.set_reservoir(sp, kT);
             },
             "radii"_a, "drag"_a, "activities"_a, "kT"_a)
        .def("exchange",
             [](BrownianEngine& e, Array2 u) {
                 if (u.shape(1) != 6)
                     throw std::invalid_argument("exchange: expected uniforms of shape (m, 6)");
                 const std::size_t m = u.shape(0);
                 nb::gil_scoped_release release;
                 return e.exchange(u.data(), m);
             },
             "uniforms"_a,
             "Grand-canonical insertion/deletion attempts, one per row of 6 uniforms in [0, 1); "
             "returns the number accepted.")
        .def("insertion_acceptance",
             [](BrownianEngine& e, Array1 x, std::size_t species) {
                 check_point(x);
                 return e.insertion_acceptance(x.data(), species);
             },
             "position"_a, "species"_a = 0)
        .def("deletion_acceptance", &BrownianEngine::deletion_acceptance, "particle"_a)
        .def("insert",
             [](BrownianEngine& e, Array1 x, std::size_t species) {
                 check_point(x);
                 e.insert(x.data(), species);
             },
             "position"_a, "species"_a = 0)
        .def("remove", &BrownianEngine::remove, "particle"_a)
        .def("beta_wall_energy", &BrownianEngine::beta_wall_energy, "y"_a)
        .def("set_positions",
             [](BrownianEngine& e, Array2 pos) {
                 check_shape_n3(pos.shape(0), pos.shape(1), e.size(), "positions");
                 e.set_positions(pos.data());
             },
             "positions"_a)
        .def("set_images",
             [](BrownianEngine& e, IArray2 img) {
                 check_shape_n3(img.shape(0), img.shape(1), e.size(), "images");
                 e.set_images(img.data());
             },
             "images"_a)
        .def("set_total_displacement",
             [](BrownianEngine& e, Array2 d) {
                 check_shape_n3(d.shape(0), d.shape(1), e.size(), "displacement");
                 e.set_total_displacement(d.data());
             },
             "displacement"_a)
        .def("set_walls",
             [](BrownianEngine& e, bool enabled, double y_bottom, double y_top, double epsilon,
                double sigma, double alpha, double r_cut, bool implicit) {
                 WallLJParams p;
                 p.epsilon = epsilon;
                 p.sigma = sigma;
                 p.alpha = alpha;
                 p.r_cut = r_cut;
                 e.set_walls(enabled, y_bottom, y_top, p, implicit);
             },
             "enabled"_a, "y_bottom"_a, "y_top"_a, "epsilon"_a, "sigma"_a, "alpha"_a, "r_cut"_a,
             "implicit"_a)
        .def("invalidate_pairs", &BrownianEngine::invalidate_pairs)
        .def("set_hard_sphere_sweeps", &BrownianEngine::set_hard_sphere_sweeps, "max_sweeps"_a,
             "tolerance"_a)
        .def("largest_overlap", &BrownianEngine::largest_overlap,
             "Largest overlap of the current configuration over (a_i + a_j).")
        .def("set_strain", &BrownianEngine::set_strain, "strain"_a)
        .def("rescale", &BrownianEngine::rescale, "Lx"_a, "Lz"_a)
        .def("step",
             [](BrownianEngine& e, Array2 dx, double dt, double dgamma) {
                 check_shape_n3(dx.shape(0), dx.shape(1), e.size(), "displacement");
                 nb::gil_scoped_release release;
                 return e.step(dx.data(), dt, dgamma);
             },
             "dx_free"_a, "dt"_a, "dgamma"_a = 0.0,
             "Advance one step; returns the largest overlap over (a_i + a_j) of this step.")
        .def("take_accumulators",
             [](BrownianEngine& e) { return accumulators_dict(e.take_accumulators()); });

    m.def("wall_implicit_step",
          [](double epsilon, double sigma, double alpha, double r_cut, double r_free, double zeta,
             double dt) {
              WallLJParams p;
              p.epsilon = epsilon;
              p.sigma = sigma;
              p.alpha = alpha;
              p.r_cut = r_cut;
              const WallStep s = wall_implicit_step(p, r_free, zeta, dt);
              return std::make_tuple(s.r, s.force);
          },
          "epsilon"_a, "sigma"_a, "alpha"_a, "r_cut"_a, "r_free"_a, "zeta"_a, "dt"_a);

    m.def("carnahan_starling",
          [](double phi) {
              if (!(phi >= 0.0 && phi < 1.0))
                  throw std::invalid_argument("phi: must lie in [0, 1)");
              return std::make_tuple(carnahan_starling_z(phi), carnahan_starling_mu_excess(phi));
          },
          "phi"_a, "(Z = p / (rho kT), beta mu_ex) of the Carnahan-Starling hard-sphere fluid.");
}
