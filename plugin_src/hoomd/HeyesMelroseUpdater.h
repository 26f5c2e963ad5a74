// The Heyes-Melrose hard-sphere constraint for Brownian dynamics as a HOOMD-blue Updater.
#pragma once

#include "ConfsuspCommon.h"
#include "core/contact.hpp"

#include <hoomd/Updater.h>
#include <hoomd/md/NeighborList.h>

#include <pybind11/pybind11.h>

#include <array>
#include <memory>
#include <stdexcept>

namespace hoomd
    {
namespace confsusp
    {

/// After each free Brownian step, every overlapping pair (overlap delta = a_i + a_j - r)
/// is pushed apart along its line of centres by delta, split in proportion to the
/// mobilities 1/zeta_i, 1/zeta_j with zeta = 6 pi eta_f a (Stokes drag of the sphere's
/// own radius). All corrections are computed from the same configuration and then
/// applied (a Jacobi sweep, as in the embedded engine). The equivalent pair force
/// F = delta / (dt (1/zeta_i + 1/zeta_j)) gives the hard-sphere virial W of the sweep.
class PYBIND11_EXPORT HeyesMelroseUpdater : public Updater
    {
    public:
    HeyesMelroseUpdater(std::shared_ptr<SystemDefinition> sysdef,
                        std::shared_ptr<Trigger> trigger,
                        std::shared_ptr<md::NeighborList> nlist);
    ~HeyesMelroseUpdater() override;

    void update(uint64_t timestep) override;

    double getViscosity() const
        {
        return m_viscosity;
        }
    void setViscosity(double v);
    double getDt() const
        {
        return m_dt;
        }
    void setDt(double dt);

    void setEnabled(pybind11::tuple types, bool on);
    bool getEnabled(pybind11::tuple types);

    double getVolume() const
        {
        return m_volume;
        }
    void setVolume(double v)
        {
        if (!(v >= 0.0))
            throw std::invalid_argument("volume must be positive (or 0 for the box volume)");
        m_volume = v;
        }
    /// sigma = -W / V of the last sweep (row-major 9 numbers).
    pybind11::list getStress();

    /// W of the last sweep (row-major 9 numbers).
    pybind11::list getVirialTensor() const;
    unsigned long getNOverlaps() const
        {
        return m_n_overlaps;
        }
    double getOverlapMax() const
        {
        return m_overlap_max;
        }

    private:
#ifdef ENABLE_MPI
    /// Ghost fields the rule reads (an updater is not asked by the integrator).
    CommFlags requestedCommFlags(uint64_t timestep);
    std::shared_ptr<Communicator> m_comm;
#endif
    std::shared_ptr<md::NeighborList> m_nlist;
    TypePairRange m_range;
    double m_viscosity = 1.0;
    double m_dt = 0.0;
    double m_volume = 0.0;
    std::array<double, 9> m_W {};
    unsigned long m_n_overlaps = 0;
    double m_overlap_max = 0.0;
    };

namespace detail
    {
void export_HeyesMelroseUpdater(pybind11::module& m);
    } // namespace detail

    } // namespace confsusp
    } // namespace hoomd
