// Implementation of the lubrication and contact ForceComputes (see PairForces.h).
#include "PairForces.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace hoomd
    {
namespace confsusp
    {

using ::confsusp::Vec3;

PairForceBase::PairForceBase(std::shared_ptr<SystemDefinition> sysdef,
                             std::shared_ptr<md::NeighborList> nlist)
    : ForceCompute(sysdef),
      m_nlist(nlist),
      m_range(sysdef, nlist)
    {
    }

static std::pair<unsigned int, unsigned int> type_pair(const TypePairRange& range,
                                                       pybind11::tuple types)
    {
    if (pybind11::len(types) != 2)
        throw std::invalid_argument("expected a pair of particle type names");
    return {range.typeIndex(types[0].cast<std::string>()),
            range.typeIndex(types[1].cast<std::string>())};
    }

void PairForceBase::setEnabled(pybind11::tuple types, bool on)
    {
    const auto t = type_pair(m_range, types);
    m_range.setEnabled(t.first, t.second, on);
    m_nlist->notifyRCutMatrixChange();
    }

bool PairForceBase::getEnabled(pybind11::tuple types)
    {
    const auto t = type_pair(m_range, types);
    return m_range.enabled(t.first, t.second);
    }

double PairForceBase::getRCut(pybind11::tuple types)
    {
    const auto t = type_pair(m_range, types);
    return m_range.rCut(t.first, t.second);
    }

pybind11::list PairForceBase::getVirialTensor() const
    {
    pybind11::list out;
    for (size_t k = 0; k < 9; ++k)
        out.append(m_W[k] + m_W_squeeze[k]);
    return out;
    }

void PairForceBase::setVolume(double v)
    {
    if (!(v >= 0.0))
        throw std::invalid_argument("volume must be positive (or 0 for the box volume)");
    m_volume = v;
    }

pybind11::list PairForceBase::getStress()
    {
    const double V = m_volume > 0.0 ? m_volume : double(m_pdata->getGlobalBox().getVolume());
    pybind11::list out;
    for (size_t k = 0; k < 9; ++k)
        out.append(-(m_W[k] + m_W_squeeze[k]) / V);
    return out;
    }

void PairForceBase::computeOnce(uint64_t timestep)
    {
    if (!m_have_result || m_last_step != timestep)
        compute(timestep);
    }

pybind11::tuple PairForceBase::getTypeForce(const std::string& type_name) const
    {
    const unsigned int t = m_range.typeIndex(type_name);
    Vec3 f = m_type_force.at(t);
    if (t < m_type_force_squeeze.size())
        f += m_type_force_squeeze[t];
    return pybind11::make_tuple(f.x, f.y, f.z);
    }

pybind11::tuple PairForceBase::getGroupForce(std::shared_ptr<ParticleGroup> group)
    {
    const vec3<double> f = calcForceGroup(group);
    return pybind11::make_tuple(f.x, f.y, f.z);
    }

void PairForceBase::begin(uint64_t timestep, const std::function<double(double, double)>& extra)
    {
    m_range.update(extra);
    m_nlist->compute(timestep);
    m_W.fill(0.0);
    m_n_pairs = 0;
    m_type_force.assign(m_pdata->getNTypes(), Vec3{});
    m_last_step = timestep;
    m_have_result = true;
        {
        ArrayHandle<Scalar4> h_force(m_force, access_location::host, access_mode::overwrite);
        ArrayHandle<Scalar4> h_torque(m_torque, access_location::host, access_mode::overwrite);
        ArrayHandle<Scalar> h_virial(m_virial, access_location::host, access_mode::overwrite);
        std::memset(static_cast<void*>(h_force.data),
                    0,
                    sizeof(Scalar4) * m_force.getNumElements());
        std::memset(static_cast<void*>(h_torque.data),
                    0,
                    sizeof(Scalar4) * m_torque.getNumElements());
        std::memset(static_cast<void*>(h_virial.data),
                    0,
                    sizeof(Scalar) * m_virial.getNumElements());
        }
    }

static void accumulate(std::array<double, 9>& W, double weight, const Vec3& r, const Vec3& f)
    {
    const double rv[3] = {r.x, r.y, r.z};
    const double fv[3] = {f.x, f.y, f.z};
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            W[3 * a + b] += weight * rv[a] * fv[b];
    }

// ---------------------------------------------------------------------------------------
// Lubrication

LubricationForce::LubricationForce(std::shared_ptr<SystemDefinition> sysdef,
                                   std::shared_ptr<md::NeighborList> nlist)
    : PairForceBase(sysdef, nlist)
    {
    }

void LubricationForce::setViscosity(double v)
    {
    if (!(v > 0.0))
        throw std::invalid_argument("viscosity must be positive");
    m_lub.viscosity = v;
    }

void LubricationForce::setHMin(double v)
    {
    if (!(v > 0.0))
        throw std::invalid_argument("h_min must be positive");
    m_lub.h_min = v;
    }

void LubricationForce::setHMax(double v)
    {
    if (!(v > 0.0))
        throw std::invalid_argument("h_max must be positive");
    m_lub.h_max = v;
    }

std::string LubricationForce::getGapScale() const
    {
    return m_lub.gap_scale == ::confsusp::GapScale::ReducedRadius ? "reduced_radius"
                                                                  : "mean_radius";
    }

void LubricationForce::setGapScale(const std::string& name)
    {
    if (name == "reduced_radius")
        m_lub.gap_scale = ::confsusp::GapScale::ReducedRadius;
    else if (name == "mean_radius")
        m_lub.gap_scale = ::confsusp::GapScale::MeanRadius;
    else
        throw std::invalid_argument("gap_scale must be 'reduced_radius' or 'mean_radius'");
    }

#ifdef ENABLE_MPI
CommFlags LubricationForce::getRequestedCommFlags(uint64_t timestep)
    {
    CommFlags flags = ForceCompute::getRequestedCommFlags(timestep);
    flags[comm_flag::velocity] = 1;
    flags[comm_flag::orientation] = 1;
    flags[comm_flag::diameter] = 1;
    flags[comm_flag::tag] = 1; // to find the angular velocities of ghosts
    return flags;
    }

void LubricationForce::ghostAngularVelocities()
    {
    // HOOMD-blue 4.x does not send the angular momenta of ghost particles: every rank
    // shares the spins of its local particles (O(N) data per step; enough for the few
    // ranks of a workstation or a node), and each ghost looks its owner's up by tag.
    const unsigned int n_local = m_pdata->getN();
    const unsigned int n_ghost = m_pdata->getNGhosts();
    std::vector<double> send(4 * size_t(n_local));
    ArrayHandle<unsigned int> h_tag(m_pdata->getTags(), access_location::host, access_mode::read);
    for (unsigned int k = 0; k < n_local; ++k)
        {
        send[4 * k] = double(h_tag.data[k]);
        send[4 * k + 1] = m_omega[k].x;
        send[4 * k + 2] = m_omega[k].y;
        send[4 * k + 3] = m_omega[k].z;
        }
    const std::vector<double> all = allgather_doubles(m_exec_conf, send);
    m_omega_by_tag.assign(size_t(m_pdata->getMaximumTag()) + 1, Vec3{});
    for (size_t k = 0; k + 3 < all.size(); k += 4)
        m_omega_by_tag[size_t(all[k])] = Vec3{all[k + 1], all[k + 2], all[k + 3]};
    for (unsigned int k = n_local; k < n_local + n_ghost; ++k)
        m_omega[k] = m_omega_by_tag[h_tag.data[k]];
    }
#endif

void LubricationForce::computeForces(uint64_t timestep)
    {
    const ::confsusp::LubricationParams lub = m_lub;
    begin(timestep,
          [lub](double a, double b)
          { return lub.h_max * ::confsusp::gap_scale_length(lub.gap_scale, a, b); });

    ArrayHandle<Scalar4> h_pos(m_pdata->getPositions(), access_location::host, access_mode::read);
    ArrayHandle<Scalar4> h_vel(m_pdata->getVelocities(), access_location::host, access_mode::read);
    ArrayHandle<Scalar4> h_q(m_pdata->getOrientationArray(),
                             access_location::host,
                             access_mode::read);
    ArrayHandle<Scalar4> h_p(m_pdata->getAngularMomentumArray(),
                             access_location::host,
                             access_mode::read);
    ArrayHandle<Scalar3> h_I(m_pdata->getMomentsOfInertiaArray(),
                             access_location::host,
                             access_mode::read);
    ArrayHandle<Scalar> h_d(m_pdata->getDiameters(), access_location::host, access_mode::read);
    ArrayHandle<Scalar4> h_force(m_force, access_location::host, access_mode::readwrite);
    ArrayHandle<Scalar4> h_torque(m_torque, access_location::host, access_mode::readwrite);
    ArrayHandle<Scalar> h_virial(m_virial, access_location::host, access_mode::readwrite);

    const size_t pitch = m_virial_pitch;
    const double jump = m_image_shear_rate * double(m_pdata->getGlobalBox().getL().y);
    const ::confsusp::ContactParams no_contact;
    // angular velocities and radii once per particle (local and ghost), not per pair visit
    const unsigned int n_all = m_pdata->getN() + m_pdata->getNGhosts();
    m_omega.resize(n_all);
    m_radius.resize(n_all);
    for (unsigned int k = 0; k < n_all; ++k)
        {
        m_omega[k] = angular_velocity(h_q.data[k], h_p.data[k], h_I.data[k]);
        m_radius[k] = 0.5 * double(h_d.data[k]);
        }
#ifdef ENABLE_MPI
    if (m_sysdef->isDomainDecomposed())
        ghostAngularVelocities();
#endif
    // the species-pair constants once per step (the embedded engine's fast kernel; the
    // same arithmetic as pair_interaction), or the core's function for polydisperse systems
    const ::confsusp::PairTypeTable table(m_radius.data(), n_all, lub, true);
    ::confsusp::CoefficientCache cache;
    double n_pairs = 0.0;
    const bool record_squeeze = !lub.squeeze_in_force;
    m_squeeze_records.clear();
    ArrayHandle<unsigned int> h_tag(m_pdata->getTags(), access_location::host, access_mode::read);

    for_each_pair(m_pdata,
                  m_nlist,
                  [&](unsigned int i,
                      unsigned int j,
                      const Vec3& r_ij,
                      int crossings,
                      bool write_j,
                      double weight)
                  {
                      const unsigned int ti = __scalar_as_int(h_pos.data[i].w);
                      const unsigned int tj = __scalar_as_int(h_pos.data[j].w);
                      if (!m_range.enabled(ti, tj))
                          return;
                      Vec3 v_j = as_vec3(h_vel.data[j]);
                      v_j.x += double(crossings) * jump;
                      const Vec3 v_i = as_vec3(h_vel.data[i]);
                      ::confsusp::FastPairResult res;
                      if (table.usable())
                          ::confsusp::fast_pair<true>(r_ij,
                                                      table.get(i, j),
                                                      v_i,
                                                      v_j,
                                                      m_omega[i],
                                                      m_omega[j],
                                                      lub,
                                                      no_contact,
                                                      res);
                      else
                          {
                          const ::confsusp::PairResult p = ::confsusp::pair_interaction(r_ij,
                                                                                        m_radius[i],
                                                                                        m_radius[j],
                                                                                        v_i,
                                                                                        v_j,
                                                                                        m_omega[i],
                                                                                        m_omega[j],
                                                                                        lub,
                                                                                        no_contact,
                                                                                        true,
                                                                                        &cache);
                          res.lubricated = p.lubricated;
                          res.force_hydro_i = p.force_hydro_i;
                          res.torque_i = p.torque_i;
                          res.torque_j = p.torque_j;
                          res.squeeze = p.squeeze;
                          res.normal = p.normal;
                          }
                      if (!res.lubricated)
                          return;
                      // a pair met from both sides (a ghost partner, a full list) is recorded once
                      if (record_squeeze && (weight == 1.0 || h_tag.data[i] < h_tag.data[j]))
                          {
                          SqueezeRecord rec;
                          rec.tag_a = h_tag.data[i];
                          rec.tag_b = h_tag.data[j];
                          rec.type_a = ti;
                          rec.type_b = tj;
                          rec.n = res.normal;
                          rec.r = r_ij;
                          rec.c = res.squeeze;
                          rec.u_image = res.normal.x * double(crossings) * jump;
                          rec.vn_a = ::confsusp::dot(res.normal, v_i);
                          rec.vn_b = ::confsusp::dot(res.normal, as_vec3(h_vel.data[j]));
                          if (rec.tag_a
                              > rec.tag_b) // the rate n . (v_a - v_b) - u_image is unchanged
                              {
                              std::swap(rec.tag_a, rec.tag_b);
                              std::swap(rec.type_a, rec.type_b);
                              rec.n = -1.0 * rec.n;
                              rec.r = -1.0 * rec.r;
                              const double vn_a = -rec.vn_b, vn_b = -rec.vn_a;
                              rec.vn_a = vn_a;
                              rec.vn_b = vn_b;
                              }
                          m_squeeze_records.push_back(rec);
                          }
                      const Vec3& f = res.force_hydro_i;
                      m_type_force[ti] += f;
                      h_force.data[i].x += Scalar(f.x);
                      h_force.data[i].y += Scalar(f.y);
                      h_force.data[i].z += Scalar(f.z);
                      h_torque.data[i].x += Scalar(res.torque_i.x);
                      h_torque.data[i].y += Scalar(res.torque_i.y);
                      h_torque.data[i].z += Scalar(res.torque_i.z);
                      add_half_virial(h_virial.data, pitch, i, r_ij, f);
                      if (write_j)
                          {
                          m_type_force[tj] -= f;
                          h_force.data[j].x -= Scalar(f.x);
                          h_force.data[j].y -= Scalar(f.y);
                          h_force.data[j].z -= Scalar(f.z);
                          h_torque.data[j].x += Scalar(res.torque_j.x);
                          h_torque.data[j].y += Scalar(res.torque_j.y);
                          h_torque.data[j].z += Scalar(res.torque_j.z);
                          add_half_virial(h_virial.data, pitch, j, r_ij, f);
                          }
                      accumulate(m_W, weight, r_ij, f);
                      n_pairs += weight;
                  });
    reduce_tensor(m_sysdef, m_W.data(), 9);
    reduce_tensor(m_sysdef, &n_pairs, 1);
    reduce_tensor(m_sysdef, &m_type_force[0].x, int(3 * m_type_force.size()));
    m_n_pairs = static_cast<unsigned long>(std::lround(n_pairs));
    if (record_squeeze)
        {
        finishSqueezeRecords();
        // until a kick sets them: the squeeze at the evaluation's velocities (the state a
        // run starts from, as the embedded engine samples it)
        std::array<double, 9> W{};
        std::vector<Vec3> type_force(m_pdata->getNTypes());
        for (const SqueezeRecord& q : m_squeeze_records)
            add_squeeze_totals(q, q.vn_a - q.vn_b - q.u_image, W, type_force);
        setSqueezeTotals(W, type_force);
        }
    }

void LubricationForce::finishSqueezeRecords()
    {
#ifdef ENABLE_MPI
    if (m_sysdef->isDomainDecomposed())
        {
        // every rank gets every record (O(pairs) data per evaluation, as the spins)
        constexpr int width = 14;
        std::vector<double> send;
        send.reserve(width * m_squeeze_records.size());
        for (const SqueezeRecord& q : m_squeeze_records)
            {
            const double row[width] = {double(q.tag_a),
                                       double(q.tag_b),
                                       double(q.type_a),
                                       double(q.type_b),
                                       q.n.x,
                                       q.n.y,
                                       q.n.z,
                                       q.r.x,
                                       q.r.y,
                                       q.r.z,
                                       q.c,
                                       q.u_image,
                                       q.vn_a,
                                       q.vn_b};
            send.insert(send.end(), row, row + width);
            }
        const std::vector<double> all = allgather_doubles(m_exec_conf, send);
        m_squeeze_records.resize(all.size() / width);
        for (size_t k = 0; k < m_squeeze_records.size(); ++k)
            {
            const double* row = &all[width * k];
            SqueezeRecord& q = m_squeeze_records[k];
            q.tag_a = (unsigned int)row[0];
            q.tag_b = (unsigned int)row[1];
            q.type_a = (unsigned int)row[2];
            q.type_b = (unsigned int)row[3];
            q.n = Vec3{row[4], row[5], row[6]};
            q.r = Vec3{row[7], row[8], row[9]};
            q.c = row[10];
            q.u_image = row[11];
            q.vn_a = row[12];
            q.vn_b = row[13];
            }
        }
#endif
    std::sort(m_squeeze_records.begin(),
              m_squeeze_records.end(),
              [](const SqueezeRecord& x, const SqueezeRecord& y)
              { return x.tag_a != y.tag_a ? x.tag_a < y.tag_a : x.tag_b < y.tag_b; });
    }

// ---------------------------------------------------------------------------------------
// Contact

ContactForce::ContactForce(std::shared_ptr<SystemDefinition> sysdef,
                           std::shared_ptr<md::NeighborList> nlist)
    : PairForceBase(sysdef, nlist)
    {
    }

std::string ContactForce::getLaw() const
    {
    return m_con.law == ::confsusp::ContactLaw::Hookean ? "hookean" : "hertzian";
    }

void ContactForce::setLaw(const std::string& name)
    {
    if (name == "hookean")
        m_con.law = ::confsusp::ContactLaw::Hookean;
    else if (name == "hertzian")
        m_con.law = ::confsusp::ContactLaw::Hertzian;
    else
        throw std::invalid_argument("law must be 'hookean' or 'hertzian'");
    }

void ContactForce::setStiffness(double k)
    {
    if (!(k > 0.0))
        throw std::invalid_argument("stiffness must be positive");
    m_con.stiffness = k;
    }

#ifdef ENABLE_MPI
CommFlags ContactForce::getRequestedCommFlags(uint64_t timestep)
    {
    CommFlags flags = ForceCompute::getRequestedCommFlags(timestep);
    flags[comm_flag::diameter] = 1;
    return flags;
    }
#endif

void ContactForce::computeForces(uint64_t timestep)
    {
    begin(timestep, [](double, double) { return 0.0; });
    m_overlap_sum = 0.0;
    m_overlap_max = 0.0;

    ArrayHandle<Scalar4> h_pos(m_pdata->getPositions(), access_location::host, access_mode::read);
    ArrayHandle<Scalar> h_d(m_pdata->getDiameters(), access_location::host, access_mode::read);
    ArrayHandle<Scalar4> h_force(m_force, access_location::host, access_mode::readwrite);
    ArrayHandle<Scalar> h_virial(m_virial, access_location::host, access_mode::readwrite);

    const size_t pitch = m_virial_pitch;
    const ::confsusp::LubricationParams unused;
    const ::confsusp::ContactParams con = m_con;
    const Vec3 zero;
    double n_pairs = 0.0;
    const unsigned int n_all = m_pdata->getN() + m_pdata->getNGhosts();
    m_radius.resize(n_all);
    for (unsigned int k = 0; k < n_all; ++k)
        m_radius[k] = 0.5 * double(h_d.data[k]);
    const ::confsusp::PairTypeTable table(m_radius.data(), n_all, unused, false);

    for_each_pair(m_pdata,
                  m_nlist,
                  [&](unsigned int i,
                      unsigned int j,
                      const Vec3& r_ij,
                      int,
                      bool write_j,
                      double weight)
                  {
                      const unsigned int ti = __scalar_as_int(h_pos.data[i].w);
                      const unsigned int tj = __scalar_as_int(h_pos.data[j].w);
                      if (!m_range.enabled(ti, tj))
                          return;
                      const double a_i = m_radius[i];
                      const double a_j = m_radius[j];
                      ::confsusp::FastPairResult res;
                      if (table.usable())
                          ::confsusp::fast_pair<false>(r_ij,
                                                       table.get(i, j),
                                                       zero,
                                                       zero,
                                                       zero,
                                                       zero,
                                                       unused,
                                                       con,
                                                       res);
                      else
                          {
                          const ::confsusp::PairResult p = ::confsusp::pair_interaction(r_ij,
                                                                                        a_i,
                                                                                        a_j,
                                                                                        zero,
                                                                                        zero,
                                                                                        zero,
                                                                                        zero,
                                                                                        unused,
                                                                                        con,
                                                                                        false);
                          res.in_contact = p.in_contact;
                          res.overlap = p.overlap;
                          res.force_contact_i = p.force_contact_i;
                          }
                      if (!res.in_contact)
                          return;
                      const Vec3& f = res.force_contact_i;
                      const double e_half = 0.5
                          * ::confsusp::contact_energy(con, res.overlap, a_i * a_j / (a_i + a_j));
                      m_type_force[ti] += f;
                      h_force.data[i].x += Scalar(f.x);
                      h_force.data[i].y += Scalar(f.y);
                      h_force.data[i].z += Scalar(f.z);
                      h_force.data[i].w += Scalar(e_half);
                      add_half_virial(h_virial.data, pitch, i, r_ij, f);
                      if (write_j)
                          {
                          m_type_force[tj] -= f;
                          h_force.data[j].x -= Scalar(f.x);
                          h_force.data[j].y -= Scalar(f.y);
                          h_force.data[j].z -= Scalar(f.z);
                          h_force.data[j].w += Scalar(e_half);
                          add_half_virial(h_virial.data, pitch, j, r_ij, f);
                          }
                      accumulate(m_W, weight, r_ij, f);
                      n_pairs += weight;
                      m_overlap_sum += weight * res.overlap;
                      m_overlap_max = std::max(m_overlap_max, res.overlap);
                  });
    reduce_tensor(m_sysdef, m_W.data(), 9);
    reduce_tensor(m_sysdef, &n_pairs, 1);
    reduce_tensor(m_sysdef, &m_overlap_sum, 1);
#ifdef ENABLE_MPI
    if (m_sysdef->isDomainDecomposed())
        MPI_Allreduce(MPI_IN_PLACE,
                      &m_overlap_max,
                      1,
                      MPI_DOUBLE,
                      MPI_MAX,
                      m_exec_conf->getMPICommunicator());
#endif
    reduce_tensor(m_sysdef, &m_type_force[0].x, int(3 * m_type_force.size()));
    m_n_pairs = static_cast<unsigned long>(std::lround(n_pairs));
    }

// ---------------------------------------------------------------------------------------
// Python bindings

namespace detail
    {
void export_PairForces(pybind11::module& m)
    {
    pybind11::class_<PairForceBase, ForceCompute, std::shared_ptr<PairForceBase>>(m,
                                                                                  "PairForceBase")
        .def("setEnabled", &PairForceBase::setEnabled)
        .def("getEnabled", &PairForceBase::getEnabled)
        .def("getRCut", &PairForceBase::getRCut)
        .def("getVirialTensor", &PairForceBase::getVirialTensor)
        .def("getGroupForce", &PairForceBase::getGroupForce)
        .def("getTypeForce", &PairForceBase::getTypeForce)
        .def("computeOnce", &PairForceBase::computeOnce)
        .def("getNPairs", &PairForceBase::getNPairs)
        .def_property("volume", &PairForceBase::getVolume, &PairForceBase::setVolume)
        .def("getStress", &PairForceBase::getStress);

    pybind11::class_<LubricationForce,
                     PairForceBase,
                     std::shared_ptr<LubricationForce>>(m, "LubricationForce")
        .def(pybind11::init<std::shared_ptr<SystemDefinition>, std::shared_ptr<md::NeighborList>>())
        .def_property("viscosity", &LubricationForce::getViscosity, &LubricationForce::setViscosity)
        .def_property("h_min", &LubricationForce::getHMin, &LubricationForce::setHMin)
        .def_property("h_max", &LubricationForce::getHMax, &LubricationForce::setHMax)
        .def_property("gap_scale", &LubricationForce::getGapScale, &LubricationForce::setGapScale)
        .def_property("image_shear_rate",
                      &LubricationForce::getImageShearRate,
                      &LubricationForce::setImageShearRate)
        .def_property_readonly("implicit_squeeze", &LubricationForce::getImplicitSqueeze)
        .def("getNSqueezeRecords",
             [](const LubricationForce& f) { return f.squeezeRecords().size(); });

    pybind11::class_<ContactForce, PairForceBase, std::shared_ptr<ContactForce>>(m, "ContactForce")
        .def(pybind11::init<std::shared_ptr<SystemDefinition>, std::shared_ptr<md::NeighborList>>())
        .def_property("law", &ContactForce::getLaw, &ContactForce::setLaw)
        .def_property("stiffness", &ContactForce::getStiffness, &ContactForce::setStiffness)
        .def("getOverlapSum", &ContactForce::getOverlapSum)
        .def("getOverlapMax", &ContactForce::getOverlapMax);
    }
    } // namespace detail

    } // namespace confsusp
    } // namespace hoomd
