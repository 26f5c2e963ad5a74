// Lubrication and contact forces of the lubrication-repulsion model as HOOMD-blue
// ForceComputes. Every pair goes through confsusp::pair_interaction (plugin_src/core),
// the same function the embedded engine calls.
#pragma once

#include "ConfsuspCommon.h"
#include "core/pair_kernel.hpp"
#include "core/pair_physics.hpp"
#include "core/vec3.hpp"

#include <hoomd/ForceCompute.h>
#include <hoomd/md/NeighborList.h>

#include <pybind11/pybind11.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace hoomd
    {
namespace confsusp
    {

/// Common part: the neighbour list, the per-type-pair switches, and the system-wide
/// pair virial W = sum_pairs r_ij (x) F_ij (full 3x3, row-major; r_ij = x_i - x_j and
/// F_ij the force on i) of the last evaluation.
class PYBIND11_EXPORT PairForceBase : public ForceCompute
    {
public:
    PairForceBase(std::shared_ptr<SystemDefinition> sysdef,
                  std::shared_ptr<md::NeighborList> nlist);
    virtual ~PairForceBase() = default;

    void setEnabled(pybind11::tuple types, bool on);
    bool getEnabled(pybind11::tuple types);

    /// Cut-off (centre to centre) requested from the neighbour list for a type pair.
    double getRCut(pybind11::tuple types);

    /// W of the last evaluation as a list of 9 numbers (row-major).
    pybind11::list getVirialTensor() const;

    /// Sum of the forces on the particles of a group (e.g. a wall).
    pybind11::tuple getGroupForce(std::shared_ptr<ParticleGroup> group);

    /// Sum of the forces on the particles of a type in the last evaluation (all ranks).
    pybind11::tuple getTypeForce(const std::string& type_name) const;

    /// Evaluate unless this step has been evaluated already. HOOMD-blue's compute() also
    /// re-evaluates after particles were reordered (under MPI, after every migration), at
    /// the full-step velocities; the totals of the step's own evaluation (at the
    /// half-step velocities, the ones that moved the particles) are kept instead.
    void computeOnce(uint64_t timestep);

    unsigned long getNPairs() const
        {
        return m_n_pairs;
        }

    /// Volume V of the stress sigma = -W / V; 0 means the volume of the box.
    double getVolume() const
        {
        return m_volume;
        }
    void setVolume(double v);

    /// sigma = -W / V of the last evaluation (row-major 9 numbers).
    pybind11::list getStress();

protected:
    double m_volume = 0.0;
    std::vector<double> m_radius; // radii of the local and ghost particles, this step
    std::shared_ptr<md::NeighborList> m_nlist;
    TypePairRange m_range;
    std::array<double, 9> m_W{};
    std::vector<::confsusp::Vec3> m_type_force; // total force per particle type
    // forces applied outside the evaluation (the implicit squeeze): added to the totals
    std::array<double, 9> m_W_squeeze{};
    std::vector<::confsusp::Vec3> m_type_force_squeeze;
    uint64_t m_last_step = 0;
    bool m_have_result = false;
    unsigned long m_n_pairs = 0; // pairs that interacted in the last evaluation

    /// Zero the output arrays and the totals; refresh the cut-off and the list.
    void begin(uint64_t timestep, const std::function<double(double, double)>& extra);
    };

/// The squeeze of one lubricated pair, as an implicit integrator needs it: the particles
/// by tag (tag_a < tag_b), n and r = x_a - x_b (the image used) from b to a, the squeeze
/// coefficient c = eta_f R_sq, the normal velocity u_image of b's periodic image relative
/// to b (a sheared box), and the normal velocities n . v of both ends at the evaluation
/// (a prescribed end, such as a wall particle, keeps that velocity through the kick).
/// The approach rate is n . (v_a - v_b) - u_image.
struct SqueezeRecord
    {
    unsigned int tag_a = 0, tag_b = 0, type_a = 0, type_b = 0;
    ::confsusp::Vec3 n, r;
    double c = 0.0, u_image = 0.0, vn_a = 0.0, vn_b = 0.0;
    };

/// Adds the squeeze force of a record at approach rate `rate` (n . (v_a - v_b) - u_image)
/// to the virial sum W (r (x) F_a) and to the type forces.
inline void add_squeeze_totals(const SqueezeRecord& q,
                               double rate,
                               std::array<double, 9>& W,
                               std::vector<::confsusp::Vec3>& type_force)
    {
    const ::confsusp::Vec3 f = (-q.c * rate) * q.n;
    const double rv[3] = {q.r.x, q.r.y, q.r.z}, fv[3] = {f.x, f.y, f.z};
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            W[3 * a + b] += rv[a] * fv[b];
    type_force[q.type_a] += f;
    type_force[q.type_b] -= f;
    }

/// Pairwise lubrication (squeeze, shear, pump) between near-contacting spheres.
class PYBIND11_EXPORT LubricationForce : public PairForceBase
    {
public:
    LubricationForce(std::shared_ptr<SystemDefinition> sysdef,
                     std::shared_ptr<md::NeighborList> nlist);

    bool isAnisotropic() override
        {
        return true;
        }

#ifdef ENABLE_MPI
    CommFlags getRequestedCommFlags(uint64_t timestep) override;
#endif

    double getViscosity() const
        {
        return m_lub.viscosity;
        }
    void setViscosity(double v);
    double getHMin() const
        {
        return m_lub.h_min;
        }
    void setHMin(double v);
    double getHMax() const
        {
        return m_lub.h_max;
        }
    void setHMax(double v);
    /// "reduced_radius" (a_i a_j / (a_i + a_j)) or "mean_radius" ((a_i + a_j) / 2)
    std::string getGapScale() const;
    void setGapScale(const std::string& name);
    double getImageShearRate() const
        {
        return m_image_shear_rate;
        }
    void setImageShearRate(double v)
        {
        m_image_shear_rate = v;
        }

    /// Leave the squeeze out of the force, for an integration method that applies it
    /// implicitly (see ImplicitSqueeze.h); the force then records squeezeRecords().
    bool getImplicitSqueeze() const
        {
        return !m_lub.squeeze_in_force;
        }
    void setImplicitSqueeze(bool on)
        {
        if (m_lub.squeeze_in_force == !on)
            return;
        m_lub.squeeze_in_force = !on;
        if (!on)
            clearSqueezeTotals();
        // evaluate again even at a step already evaluated (with or without the squeeze)
        m_particles_sorted = true;
        }

    /// The squeeze records of the last evaluation, of every rank (the same list, sorted by
    /// (tag_a, tag_b), on every rank).
    const std::vector<SqueezeRecord>& squeezeRecords() const
        {
        return m_squeeze_records;
        }

    /// The squeeze's share of W and of the type forces, from the implicit kick that ends a
    /// step (at its velocities); added to what getVirialTensor, getStress and getTypeForce
    /// report, since the squeeze is not in the evaluated forces.
    void setSqueezeTotals(const std::array<double, 9>& W,
                          const std::vector<::confsusp::Vec3>& type_force)
        {
        m_W_squeeze = W;
        m_type_force_squeeze = type_force;
        }
    void clearSqueezeTotals()
        {
        m_W_squeeze.fill(0.0);
        m_type_force_squeeze.clear();
        }

protected:
    void computeForces(uint64_t timestep) override;

    /// Gather the records of all ranks and sort them (tag order: the same list whatever
    /// the domain decomposition).
    void finishSqueezeRecords();

    ::confsusp::LubricationParams m_lub;
    double m_image_shear_rate = 0.0;
    std::vector<SqueezeRecord> m_squeeze_records;
    std::vector<::confsusp::Vec3> m_omega; // space-frame angular velocities of this step
#ifdef ENABLE_MPI
    std::vector<::confsusp::Vec3> m_omega_by_tag; // every particle's, under MPI
    void ghostAngularVelocities();
#endif
    };

/// Repulsive contact (Hookean or Hertzian) between overlapping spheres.
class PYBIND11_EXPORT ContactForce : public PairForceBase
    {
public:
    ContactForce(std::shared_ptr<SystemDefinition> sysdef, std::shared_ptr<md::NeighborList> nlist);

#ifdef ENABLE_MPI
    CommFlags getRequestedCommFlags(uint64_t timestep) override;
#endif

    /// "hookean" or "hertzian"
    std::string getLaw() const;
    void setLaw(const std::string& name);
    double getStiffness() const
        {
        return m_con.stiffness;
        }
    void setStiffness(double k);

    double getOverlapSum() const
        {
        return m_overlap_sum;
        }
    double getOverlapMax() const
        {
        return m_overlap_max;
        }

protected:
    void computeForces(uint64_t timestep) override;

    ::confsusp::ContactParams m_con;
    double m_overlap_sum = 0.0;
    double m_overlap_max = 0.0;
    };

namespace detail
    {
void export_PairForces(pybind11::module& m);
    } // namespace detail

    } // namespace confsusp
    } // namespace hoomd
