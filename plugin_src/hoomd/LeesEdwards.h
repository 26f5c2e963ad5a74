// Lees-Edwards boundary conditions as a HOOMD-blue integration method.
#pragma once

#include "PairForces.h"

#include <hoomd/md/IntegrationMethodTwoStep.h>

#include <pybind11/pybind11.h>

#include <memory>
#include <vector>

namespace hoomd
    {
namespace confsusp
    {

/// Velocity Verlet (with the rotation of spheres, no thermostat) of a periodic box sheared
/// along x with gradient along y: the strain
///   gamma(t) = gamma_i + gamma0 sin(omega t) + gammadot_s t,   t = (step - t0_step) dt,
/// displaces the upper y image by gamma Ly along x. The box tilt is that offset wrapped
/// into [-Lx/2, Lx/2), divided by Ly (the same lattice of images, with |xy Ly| <= Lx/2,
/// so the cell list stays compact under steady shear), and a particle that
/// leaves through the top (bottom) y face comes back through the bottom (top) with its x
/// velocity lowered (raised) by the image velocity gammadot(t) Ly, gammadot = dgamma/dt.
/// HOOMD-blue's own wrap only moves the position. The method also keeps the image shear
/// rate of the registered lubrication forces equal to gammadot(t), so that pairs formed
/// across the y boundary see the image's velocity. It must integrate every particle.
///
/// Translation is HOOMD-blue's velocity Verlet (as md.methods.ConstantVolume). Rotation is
/// exact for spheres (isotropic moment of inertia, which the method checks): the space-frame
/// angular momentum gets the two half kicks of the torque, and the orientation turns by
/// omega dt at the half-step omega (a free isotropic rotor keeps its angular momentum).
/// (HOOMD-blue 4.8 does not install md/Thermostat.h, so md::TwoStepConstantVolume cannot be
/// subclassed by a component.)
class PYBIND11_EXPORT LeesEdwards : public md::IntegrationMethodTwoStep
    {
public:
    LeesEdwards(std::shared_ptr<SystemDefinition> sysdef,
                std::shared_ptr<ParticleGroup> group,
                uint64_t t0_step);
    ~LeesEdwards() override = default;

    void integrateStepOne(uint64_t timestep) override;
    void integrateStepTwo(uint64_t timestep) override;

    /// gamma and dgamma/dt at a step.
    double strain(uint64_t step) const;
    double shearRate(uint64_t step) const;

    /// Set the tilt and the image shear rate for a step (before the first force
    /// evaluation of a run).
    void applyStrain(uint64_t step);

    /// Keep this force's image shear rate equal to the box's shear rate.
    void addImageShearTarget(std::shared_ptr<LubricationForce> force)
        {
        m_targets.push_back(force);
        }

    double initial_strain = 0.0; // gamma_i
    double strain_amplitude = 0.0; // gamma0
    double omega = 0.0; // [1/time]
    double shear_rate = 0.0; // steady part gammadot_s [1/time]
    uint64_t t0_step = 0; // step at which t = 0

private:
    /// Half kick of the spins by the torques (turn: also rotate the orientations).
    void kickSpins(bool turn);
    double time(uint64_t step) const
        {
        return (double(step) - double(t0_step)) * double(m_deltaT);
        }
    std::vector<std::shared_ptr<LubricationForce>> m_targets;
    };

namespace detail
    {
void export_LeesEdwards(pybind11::module& m);
    } // namespace detail

    } // namespace confsusp
    } // namespace hoomd
