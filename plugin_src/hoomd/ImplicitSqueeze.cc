// Implementation of the implicit squeeze kick (see ImplicitSqueeze.h).
#include "ImplicitSqueeze.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#ifdef ENABLE_MPI
    #include <mpi.h>
#endif

namespace hoomd
    {
namespace confsusp
    {

using ::confsusp::SqueezeTerm;
using ::confsusp::Vec3;

ImplicitSqueeze::ImplicitSqueeze(std::shared_ptr<SystemDefinition> sysdef,
                                 std::shared_ptr<ParticleGroup> group,
                                 std::shared_ptr<LubricationForce> force_,
                                 double rtol_)
    : rtol(rtol_),
      force(force_),
      m_sysdef(sysdef),
      m_pdata(sysdef->getParticleData()),
      m_group(group)
    {
    if (!(rtol > 0.0 && rtol < 1.0))
        throw std::invalid_argument("squeeze_rtol must lie in (0, 1)");
    force->setImplicitSqueeze(true);
    }

void ImplicitSqueeze::mapGroup()
    {
    const unsigned int n = m_group->getNumMembersGlobal();
    const size_t n_tags = size_t(m_pdata->getMaximumTag()) + 1;
    // the same size and tag range: still the same members? (a filter may have changed them)
    bool same = m_dof_of_tag.size() == n_tags && m_vel.size() == 3 * size_t(n);
    for (unsigned int k = 0; same && k < n; ++k)
        same = m_dof_of_tag[m_group->getMemberTag(k)] == long(k);
    if (same)
        return;
    m_dof_of_tag.assign(n_tags, -1);
    for (unsigned int k = 0; k < n; ++k)
        m_dof_of_tag[m_group->getMemberTag(k)] = long(k);
    m_vel.assign(3 * size_t(n), 0.0);
    m_inv_mass.assign(n, 0.0);
    m_correction.assign(3 * size_t(n), 0.0);
    }

void ImplicitSqueeze::gatherVelocities()
    {
    ArrayHandle<Scalar4> h_vel(m_pdata->getVelocities(), access_location::host, access_mode::read);
    ArrayHandle<unsigned int> h_tag(m_pdata->getTags(), access_location::host, access_mode::read);
    const unsigned int n_local = m_group->getNumMembers();
#ifdef ENABLE_MPI
    if (m_sysdef->isDomainDecomposed())
        {
        // (dof, v, m) of the local members to every rank
        std::vector<double> send(5 * size_t(n_local));
        for (unsigned int k = 0; k < n_local; ++k)
            {
            const unsigned int idx = m_group->getMemberIndex(k);
            const Scalar4 v = h_vel.data[idx];
            const double row[5] = {double(m_dof_of_tag[h_tag.data[idx]]),
                                   double(v.x),
                                   double(v.y),
                                   double(v.z),
                                   double(v.w)};
            std::copy(row, row + 5, &send[5 * size_t(k)]);
            }
        const std::vector<double> all = allgather_doubles(m_pdata->getExecConf(), send);
        for (size_t k = 0; k + 4 < all.size(); k += 5)
            {
            const size_t dof = size_t(all[k]);
            m_vel[3 * dof] = all[k + 1];
            m_vel[3 * dof + 1] = all[k + 2];
            m_vel[3 * dof + 2] = all[k + 3];
            m_inv_mass[dof] = 1.0 / all[k + 4];
            }
        return;
        }
#endif
    for (unsigned int k = 0; k < n_local; ++k)
        {
        const unsigned int idx = m_group->getMemberIndex(k);
        const size_t dof = size_t(m_dof_of_tag[h_tag.data[idx]]);
        const Scalar4 v = h_vel.data[idx];
        m_vel[3 * dof] = double(v.x);
        m_vel[3 * dof + 1] = double(v.y);
        m_vel[3 * dof + 2] = double(v.z);
        m_inv_mass[dof] = 1.0 / double(v.w);
        }
    }

void ImplicitSqueeze::kick(double tau, bool sample)
    {
    mapGroup();
    const std::vector<SqueezeRecord>& records = force->squeezeRecords();
    const size_t n_types = m_pdata->getNTypes();
    std::array<double, 9> W{};
    std::vector<Vec3> type_force(n_types);
    if (records.empty())
        {
        std::fill(m_correction.begin(), m_correction.end(), 0.0);
        if (sample)
            force->setSqueezeTotals(W, type_force);
        return;
        }
    gatherVelocities();
    // the terms in dof space; an end outside the group keeps its recorded normal velocity
    m_terms.clear();
    auto dof
        = [&](unsigned int tag) { return tag < m_dof_of_tag.size() ? m_dof_of_tag[tag] : -1L; };
    for (const SqueezeRecord& q : records)
        {
        const long da = dof(q.tag_a), db = dof(q.tag_b);
        if (da < 0 && db < 0)
            continue;
        SqueezeTerm t;
        t.c = q.c;
        if (da >= 0)
            {
            t.i = int32_t(da);
            t.j = db >= 0 ? int32_t(db) : -1;
            t.n = q.n;
            t.u = db >= 0 ? q.u_image : q.u_image + q.vn_b;
            }
        else
            {
            // rate = n.(v_a - v_b) - u_image = (-n).v_b - (u_image - n.v_a)
            t.i = int32_t(db);
            t.j = -1;
            t.n = -q.n;
            t.u = q.u_image - q.vn_a;
            }
        m_terms.push_back(t);
        }
    const size_t n_dof = m_inv_mass.size();
    const ::confsusp::SqueezeSolveResult res
        = ::confsusp::solve_implicit_squeeze(m_terms,
                                             m_inv_mass.data(),
                                             n_dof,
                                             tau,
                                             m_vel.data(),
                                             rtol,
                                             max_iterations,
                                             m_correction.data());
    if (!res.converged)
        throw std::runtime_error("implicit squeeze: conjugate gradients did not converge ("
                                 + std::to_string(res.iterations) + " iterations, residual "
                                 + std::to_string(res.residual) + "); lower the time step");
    iterations += res.iterations;
    max_iterations_seen = std::max(max_iterations_seen, res.iterations);
        {
        ArrayHandle<Scalar4> h_vel(m_pdata->getVelocities(),
                                   access_location::host,
                                   access_mode::readwrite);
        ArrayHandle<unsigned int> h_tag(m_pdata->getTags(),
                                        access_location::host,
                                        access_mode::read);
        for (unsigned int k = 0; k < m_group->getNumMembers(); ++k)
            {
            const unsigned int idx = m_group->getMemberIndex(k);
            const size_t dof = size_t(m_dof_of_tag[h_tag.data[idx]]);
            h_vel.data[idx].x = Scalar(m_vel[3 * dof]);
            h_vel.data[idx].y = Scalar(m_vel[3 * dof + 1]);
            h_vel.data[idx].z = Scalar(m_vel[3 * dof + 2]);
            }
        }
    if (!sample)
        return;
    // the squeeze forces at the new velocities: the kick's impulse rate, for the stress
    for (const SqueezeRecord& q : records)
        {
        const long da = dof(q.tag_a), db = dof(q.tag_b);
        if (da < 0 && db < 0)
            continue;
        const double vn_a
            = da >= 0 ? ::confsusp::dot(q.n, ::confsusp::load(m_vel.data(), size_t(da))) : q.vn_a;
        const double vn_b
            = db >= 0 ? ::confsusp::dot(q.n, ::confsusp::load(m_vel.data(), size_t(db))) : q.vn_b;
        add_squeeze_totals(q, vn_a - vn_b - q.u_image, W, type_force);
        }
    force->setSqueezeTotals(W, type_force);
    }

    } // namespace confsusp
    } // namespace hoomd
