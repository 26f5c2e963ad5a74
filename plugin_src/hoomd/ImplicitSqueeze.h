// The backward-Euler squeeze kick of the inertial model in HOOMD-blue: the driver of
// plugin_src/core/implicit_squeeze.hpp for an integration method of the component.
#pragma once

#include "PairForces.h"
#include "core/implicit_squeeze.hpp"

#include <hoomd/ParticleGroup.h>
#include <hoomd/SystemDefinition.h>

#include <memory>
#include <vector>

namespace hoomd
    {
namespace confsusp
    {

/// After a half kick of velocity Verlet over tau = dt/2, replaces the velocities v of a
/// group's particles by the solution of
///   (M + tau D) v' = M v + tau D u,   D = sum_k c_k b_k b_k^T,  b_k = n_k (e_a - e_b),
/// with the squeeze records of the lubrication force's last evaluation (which left the
/// squeeze out of the forces). A partner outside the group (a wall particle) is
/// prescribed: it keeps the normal velocity recorded at the evaluation. The system is
/// solved whole, in the group's tag order, on every rank (the velocities and masses of
/// the group are gathered under MPI): the same arithmetic whatever the decomposition.
/// After the kick that ends a step the squeeze forces at the new velocities (the kick's
/// impulse rate) are handed to the force's stress and type totals.
class ImplicitSqueeze
    {
public:
    ImplicitSqueeze(std::shared_ptr<SystemDefinition> sysdef,
                    std::shared_ptr<ParticleGroup> group,
                    std::shared_ptr<LubricationForce> force,
                    double rtol);

    /// One kick over tau; sample: hand the squeeze totals to the force afterwards.
    void kick(double tau, bool sample);

    double rtol = 1e-6; // relative residual of the conjugate-gradient solve
    int max_iterations = 1000;
    long iterations = 0; // conjugate-gradient iterations of all kicks so far
    int max_iterations_seen = 0;
    std::shared_ptr<LubricationForce> force;

private:
    std::shared_ptr<SystemDefinition> m_sysdef;
    std::shared_ptr<ParticleData> m_pdata;
    std::shared_ptr<ParticleGroup> m_group;
    std::vector<long> m_dof_of_tag; // position of a tag in the group's tag list, or -1
    std::vector<double> m_correction; // the previous kick's v' - v (a first guess)
    std::vector<double> m_vel, m_inv_mass;
    std::vector<::confsusp::SqueezeTerm> m_terms;

    void mapGroup();
    void gatherVelocities();
    };

    } // namespace confsusp
    } // namespace hoomd
