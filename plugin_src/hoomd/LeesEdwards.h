// Velocity Verlet of spheres (optionally with the squeeze implicit) and Lees-Edwards
// boundary conditions as HOOMD-blue integration methods.
#pragma once

#include "ImplicitSqueeze.h"
#include "PairForces.h"

#include <hoomd/md/IntegrationMethodTwoStep.h>

#include <pybind11/pybind11.h>

#include <memory>
#include <vector>

namespace hoomd
    {
namespace confsusp
    {

/// Velocity Verlet of spheres (translation and exact rotation, no thermostat), with the
/// squeeze lubrication optionally taken implicitly (backward Euler after each half kick,
/// see ImplicitSqueeze.h).
///
/// Translation is HOOMD-blue's velocity Verlet (as md.methods.ConstantVolume). Rotation is
/// exact for spheres (isotropic moment of inertia, which the method checks): the space-frame
/// angular momentum gets the two half kicks of the torque, and the orientation turns by
/// omega dt at the half-step omega (a free isotropic rotor keeps its angular momentum).
/// (HOOMD-blue 4.8 does not install md/Thermostat.h, so md::TwoStepConstantVolume cannot be
/// subclassed by a component.) With the squeeze implicit, a step is
///   v += dt/2 F(x_n)/m, squeeze kick over dt/2 at x_n, x += dt v,
///   v += dt/2 F(x_{n+1})/m, squeeze kick over dt/2 at x_{n+1},
/// F the forces without the squeeze: the embedded engine's scheme.
class PYBIND11_EXPORT SphereVerlet : public md::IntegrationMethodTwoStep
    {
public:
    SphereVerlet(std::shared_ptr<SystemDefinition> sysdef, std::shared_ptr<ParticleGroup> group);
    ~SphereVerlet() override = default;

    void integrateStepOne(uint64_t timestep) override;
    void integrateStepTwo(uint64_t timestep) override;

    /// Take the squeeze of this lubrication force implicitly (it then leaves the squeeze
    /// out of its forces); rtol: relative residual of the solves.
    void setImplicitSqueeze(std::shared_ptr<LubricationForce> force, double rtol);
    bool hasImplicitSqueeze() const
        {
        return bool(m_squeeze);
        }
    /// Conjugate-gradient iterations of the implicit kicks so far (all, the largest).
    long getSqueezeIterations() const
        {
        return m_squeeze ? m_squeeze->iterations : 0;
        }
    int getSqueezeMaxIterations() const
        {
        return m_squeeze ? m_squeeze->max_iterations_seen : 0;
        }

protected:
    /// Called first in each step (a sheared box sets its strain of step + 1 here).
    virtual void beginStep(uint64_t)
        {
        }
    /// x velocity jump between a particle's frame and the frame of its upper y image at
    /// step + 1 (a sheared box; 0 otherwise).
    virtual double velocityJump(uint64_t) const
        {
        return 0.0;
        }

private:
    /// Half kick of the spins by the torques (turn: also rotate the orientations).
    void kickSpins(bool turn);
    std::unique_ptr<ImplicitSqueeze> m_squeeze;
    };

/// Lees-Edwards boundary conditions: SphereVerlet in a periodic box sheared along x with
/// gradient along y: the strain
///   gamma(t) = gamma_i + gamma0 sin(omega t) + gammadot_s t,   t = (step - t0_step) dt,
/// displaces the upper y image by gamma Ly along x. The box tilt is that offset wrapped
/// into [-Lx/2, Lx/2), divided by Ly (the same lattice of images, with |xy Ly| <= Lx/2,
/// so the cell list stays compact under steady shear), and a particle that
/// leaves through the top (bottom) y face comes back through the bottom (top) with its x
/// velocity lowered (raised) by the image velocity gammadot(t) Ly, gammadot = dgamma/dt.
/// HOOMD-blue's own wrap only moves the position. The method also keeps the image shear
/// rate of the registered lubrication forces equal to gammadot(t), so that pairs formed
/// across the y boundary see the image's velocity. It must integrate every particle.
class PYBIND11_EXPORT LeesEdwards : public SphereVerlet
    {
public:
    LeesEdwards(std::shared_ptr<SystemDefinition> sysdef,
                std::shared_ptr<ParticleGroup> group,
                uint64_t t0_step);
    ~LeesEdwards() override = default;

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

protected:
    void beginStep(uint64_t timestep) override
        {
        // the box of step + 1 first, so that the new positions are wrapped with it
        applyStrain(timestep + 1);
        }
    double velocityJump(uint64_t timestep) const override
        {
        return shearRate(timestep + 1) * double(m_pdata->getGlobalBox().getL().y);
        }

private:
    double time(uint64_t step) const
        {
        return (double(step) - double(t0_step)) * double(m_deltaT);
        }
    std::vector<std::shared_ptr<LubricationForce>> m_targets;
    };

namespace detail
    {
void export_LeesEdwards(pybind11::module& m); // and SphereVerlet
    } // namespace detail

    } // namespace confsusp
    } // namespace hoomd
