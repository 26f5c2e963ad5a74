// Shared pieces of the hoomd.confsusp component: conversions between HOOMD's data
// layout and the physics core's Vec3, the angular velocity of a particle from its
// angular momentum, and a helper that keeps the neighbour list's per-type-pair cut-off
// large enough for the largest particle of each type (the forces are diameter-aware,
// the neighbour list is not).
#pragma once

#include "core/vec3.hpp"

#include <hoomd/HOOMDMath.h>
#include <hoomd/SystemDefinition.h>
#include <hoomd/VectorMath.h>
#include <hoomd/md/NeighborList.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef ENABLE_MPI
    #include <mpi.h>
#endif

namespace hoomd
    {
namespace confsusp
    {

inline ::confsusp::Vec3 as_vec3(const Scalar3& a)
    {
    return {double(a.x), double(a.y), double(a.z)};
    }

inline ::confsusp::Vec3 as_vec3(const Scalar4& a)
    {
    return {double(a.x), double(a.y), double(a.z)};
    }

/// Space-frame angular velocity of a particle.
///
/// HOOMD stores the orientation q and the conjugate quaternion p of the angular momentum;
/// the body-frame angular momentum is L_b = (q* p).v / 2 and the body-frame angular
/// velocity is L_b / I component by component (a principal moment of zero carries no
/// rotation). The result is rotated back to the space frame.
inline ::confsusp::Vec3
angular_velocity(const Scalar4& orientation, const Scalar4& angmom, const Scalar3& inertia)
    {
    if (angmom.x == Scalar(0) && angmom.y == Scalar(0) && angmom.z == Scalar(0)
        && angmom.w == Scalar(0))
        return {0.0, 0.0, 0.0}; // not spinning (e.g. a wall particle): skip the algebra
    const quat<Scalar> q(orientation);
    const quat<Scalar> p(angmom);
    const vec3<Scalar> l_body = (conj(q) * p).v * Scalar(0.5);
    const vec3<Scalar> w_body(inertia.x > Scalar(0) ? l_body.x / inertia.x : Scalar(0),
                              inertia.y > Scalar(0) ? l_body.y / inertia.y : Scalar(0),
                              inertia.z > Scalar(0) ? l_body.z / inertia.z : Scalar(0));
    const vec3<Scalar> w = rotate(q, w_body);
    return {double(w.x), double(w.y), double(w.z)};
    }

/// Per-type-pair switches and the neighbour-list cut-off they need.
///
/// The required centre-to-centre range of a type pair is
///   r(ta, tb) = A_a + A_b + extra(A_a, A_b),
/// where A_t is the largest radius (diameter / 2) among the particles of type t and
/// `extra` is the interaction range beyond contact (the lubrication range h_max times
/// its gap scale, or zero for contact forces). The matrix handed to the neighbour list
/// only grows; a disabled type pair asks for no range at all.
class TypePairRange
    {
public:
    TypePairRange(std::shared_ptr<SystemDefinition> sysdef, std::shared_ptr<md::NeighborList> nlist)
        : m_sysdef(sysdef),
          m_pdata(sysdef->getParticleData()),
          m_nlist(nlist),
          m_ntypes(sysdef->getParticleData()->getNTypes()),
          m_enabled(m_ntypes * m_ntypes, 1)
        {
        m_r_cut
            = std::make_shared<GlobalArray<Scalar>>(m_ntypes * m_ntypes, m_pdata->getExecConf());
            {
            ArrayHandle<Scalar> h(*m_r_cut, access_location::host, access_mode::overwrite);
            std::fill(h.data, h.data + m_ntypes * m_ntypes, Scalar(0));
            }
        m_nlist->addRCutMatrix(m_r_cut);
        }

    ~TypePairRange()
        {
        m_nlist->removeRCutMatrix(m_r_cut);
        }

    unsigned int typeIndex(const std::string& name) const
        {
        return m_pdata->getTypeByName(name);
        }

    bool enabled(unsigned int ta, unsigned int tb) const
        {
        return m_enabled[ta * m_ntypes + tb] != 0;
        }

    void setEnabled(unsigned int ta, unsigned int tb, bool on)
        {
        m_enabled[ta * m_ntypes + tb] = on ? 1 : 0;
        m_enabled[tb * m_ntypes + ta] = on ? 1 : 0;
        }

    /// Grow the cut-off matrix where the current radii need it.
    void update(const std::function<double(double, double)>& extra)
        {
        std::vector<double> a_max(m_ntypes, 0.0);
            {
            ArrayHandle<Scalar4> h_pos(m_pdata->getPositions(),
                                       access_location::host,
                                       access_mode::read);
            ArrayHandle<Scalar> h_d(m_pdata->getDiameters(),
                                    access_location::host,
                                    access_mode::read);
            for (unsigned int i = 0; i < m_pdata->getN(); ++i)
                {
                const unsigned int t = __scalar_as_int(h_pos.data[i].w);
                a_max[t] = std::max(a_max[t], 0.5 * double(h_d.data[i]));
                }
            }
#ifdef ENABLE_MPI
        if (m_sysdef->isDomainDecomposed())
            MPI_Allreduce(MPI_IN_PLACE,
                          a_max.data(),
                          int(m_ntypes),
                          MPI_DOUBLE,
                          MPI_MAX,
                          m_pdata->getExecConf()->getMPICommunicator());
#endif
        bool changed = false;
            {
            ArrayHandle<Scalar> h(*m_r_cut, access_location::host, access_mode::readwrite);
            for (unsigned int ta = 0; ta < m_ntypes; ++ta)
                for (unsigned int tb = 0; tb < m_ntypes; ++tb)
                    {
                    if (!enabled(ta, tb) || a_max[ta] <= 0.0 || a_max[tb] <= 0.0)
                        continue;
                    const double need = a_max[ta] + a_max[tb] + extra(a_max[ta], a_max[tb]);
                    if (need > double(h.data[ta * m_ntypes + tb]))
                        {
                        h.data[ta * m_ntypes + tb] = Scalar(need);
                        changed = true;
                        }
                    }
            }
        if (changed)
            m_nlist->notifyRCutMatrixChange();
        }

    /// The cut-off currently requested for a type pair.
    double rCut(unsigned int ta, unsigned int tb) const
        {
        ArrayHandle<Scalar> h(*m_r_cut, access_location::host, access_mode::read);
        return double(h.data[ta * m_ntypes + tb]);
        }

private:
    std::shared_ptr<SystemDefinition> m_sysdef;
    std::shared_ptr<ParticleData> m_pdata;
    std::shared_ptr<md::NeighborList> m_nlist;
    unsigned int m_ntypes;
    std::vector<char> m_enabled;
    std::shared_ptr<GlobalArray<Scalar>> m_r_cut;
    };

/// Visit every listed pair once (half list) or twice (full list).
///
/// For each visit the callback receives the local index i, the index j (local or ghost),
/// the minimum-image separation r_ij = x_i - x_j, the number of y-boundary crossings of
/// the image of j that was used (r_ij = x_i - (x_j + n_y a_2), so the image moves with
/// n_y times the velocity jump of a sheared periodic box), whether the force on j is to
/// be written here, and the weight of this visit in a system-wide sum over pairs (1, or
/// 1/2 where the same pair is also met from j's side).
template <class Callback>
void for_each_pair(const std::shared_ptr<ParticleData>& pdata,
                   const std::shared_ptr<md::NeighborList>& nlist,
                   Callback&& callback)
    {
    const bool third_law = nlist->getStorageMode() == md::NeighborList::half;
    ArrayHandle<unsigned int> h_n_neigh(nlist->getNNeighArray(),
                                        access_location::host,
                                        access_mode::read);
    ArrayHandle<unsigned int> h_nlist(nlist->getNListArray(),
                                      access_location::host,
                                      access_mode::read);
    ArrayHandle<size_t> h_head(nlist->getHeadList(), access_location::host, access_mode::read);
    ArrayHandle<Scalar4> h_pos(pdata->getPositions(), access_location::host, access_mode::read);

    const BoxDim box = pdata->getGlobalBox();
    const Scalar Ly = box.getL().y;
    const Scalar lo_y = box.getLo().y;
    const bool periodic_y = box.getPeriodic().y != 0;
    const unsigned int N = pdata->getN();
    for (unsigned int i = 0; i < N; ++i)
        {
        const Scalar3 pi = make_scalar3(h_pos.data[i].x, h_pos.data[i].y, h_pos.data[i].z);
        const size_t head = h_head.data[i];
        const unsigned int n = h_n_neigh.data[i];
        for (unsigned int k = 0; k < n; ++k)
            {
            const unsigned int j = h_nlist.data[head + k];
            const Scalar3 pj = make_scalar3(h_pos.data[j].x, h_pos.data[j].y, h_pos.data[j].z);
            const Scalar3 raw = pi - pj;
            const Scalar3 dx = box.minImage(raw);
            int crossings = 0;
            if (periodic_y && raw.y != dx.y)
                crossings = int(std::lround(double((raw.y - dx.y) / Ly)));
            // a ghost sent across the y boundary (MPI) already sits at its image's place
            if (periodic_y && j >= N)
                crossings += int(std::floor(double((pj.y - lo_y) / Ly)));
            const bool write_j = third_law && j < N;
            const double weight = write_j ? 1.0 : 0.5;
            callback(i, j, as_vec3(dx), crossings, write_j, weight);
            }
        }
    }

/// Add the half share 0.5 * sym(r (x) F) of a pair virial to HOOMD's per-particle virial
/// (components xx, xy, xz, yy, yz, zz at stride `pitch`).
inline void add_half_virial(Scalar* virial,
                            size_t pitch,
                            unsigned int idx,
                            const ::confsusp::Vec3& r,
                            const ::confsusp::Vec3& f)
    {
    virial[0 * pitch + idx] += Scalar(0.5 * r.x * f.x);
    virial[1 * pitch + idx] += Scalar(0.25 * (r.x * f.y + r.y * f.x));
    virial[2 * pitch + idx] += Scalar(0.25 * (r.x * f.z + r.z * f.x));
    virial[3 * pitch + idx] += Scalar(0.5 * r.y * f.y);
    virial[4 * pitch + idx] += Scalar(0.25 * (r.y * f.z + r.z * f.y));
    virial[5 * pitch + idx] += Scalar(0.5 * r.z * f.z);
    }

#ifdef ENABLE_MPI
/// Every rank's `send`, concatenated in rank order, on every rank (MPI_Allgatherv).
inline std::vector<double>
allgather_doubles(const std::shared_ptr<const ExecutionConfiguration>& exec,
                  const std::vector<double>& send)
    {
    MPI_Comm comm = exec->getMPICommunicator();
    const int n_ranks = int(exec->getNRanks());
    int mine = int(send.size());
    std::vector<int> counts(n_ranks), offsets(n_ranks, 0);
    MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
    for (int r = 1; r < n_ranks; ++r)
        offsets[r] = offsets[r - 1] + counts[r - 1];
    std::vector<double> all(size_t(offsets[n_ranks - 1] + counts[n_ranks - 1]));
    MPI_Allgatherv(send.data(),
                   mine,
                   MPI_DOUBLE,
                   all.data(),
                   counts.data(),
                   offsets.data(),
                   MPI_DOUBLE,
                   comm);
    return all;
    }
#endif

/// Sum a 3x3 tensor over MPI ranks (no-op in a serial run).
inline void reduce_tensor(const std::shared_ptr<SystemDefinition>& sysdef, double* m, int n)
    {
#ifdef ENABLE_MPI
    if (sysdef->isDomainDecomposed())
        MPI_Allreduce(MPI_IN_PLACE,
                      m,
                      n,
                      MPI_DOUBLE,
                      MPI_SUM,
                      sysdef->getParticleData()->getExecConf()->getMPICommunicator());
#else
    (void)sysdef;
    (void)m;
    (void)n;
#endif
    }

    } // namespace confsusp
    } // namespace hoomd
