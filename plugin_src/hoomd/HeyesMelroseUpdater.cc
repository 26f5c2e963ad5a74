// Implementation of the Heyes-Melrose updater (see HeyesMelroseUpdater.h).
#include "HeyesMelroseUpdater.h"

#include "core/lubrication.hpp" // kPi

#include <cmath>
#include <stdexcept>
#include <vector>

namespace hoomd
    {
namespace confsusp
    {

using ::confsusp::Vec3;

HeyesMelroseUpdater::HeyesMelroseUpdater(std::shared_ptr<SystemDefinition> sysdef,
                                         std::shared_ptr<Trigger> trigger,
                                         std::shared_ptr<md::NeighborList> nlist)
    : Updater(sysdef, trigger), m_nlist(nlist), m_range(sysdef, nlist)
    {
#ifdef ENABLE_MPI
    if (m_sysdef->isDomainDecomposed())
        {
        m_comm = m_sysdef->getCommunicator().lock();
        if (m_comm)
            m_comm->getCommFlagsRequestSignal()
                .connect<HeyesMelroseUpdater, &HeyesMelroseUpdater::requestedCommFlags>(this);
        }
#endif
    }

HeyesMelroseUpdater::~HeyesMelroseUpdater()
    {
#ifdef ENABLE_MPI
    if (m_comm)
        m_comm->getCommFlagsRequestSignal()
            .disconnect<HeyesMelroseUpdater, &HeyesMelroseUpdater::requestedCommFlags>(this);
#endif
    }

#ifdef ENABLE_MPI
CommFlags HeyesMelroseUpdater::requestedCommFlags(uint64_t)
    {
    CommFlags flags(0);
    flags[comm_flag::position] = 1;
    flags[comm_flag::diameter] = 1; // the radii of ghosts
    flags[comm_flag::tag] = 1;
    return flags;
    }
#endif

void HeyesMelroseUpdater::setViscosity(double v)
    {
    if (!(v > 0.0))
        throw std::invalid_argument("viscosity must be positive");
    m_viscosity = v;
    }

void HeyesMelroseUpdater::setDt(double dt)
    {
    if (!(dt > 0.0))
        throw std::invalid_argument("dt must be positive");
    m_dt = dt;
    }

void HeyesMelroseUpdater::setEnabled(pybind11::tuple types, bool on)
    {
    if (pybind11::len(types) != 2)
        throw std::invalid_argument("expected a pair of particle type names");
    m_range.setEnabled(m_range.typeIndex(types[0].cast<std::string>()),
                       m_range.typeIndex(types[1].cast<std::string>()),
                       on);
    m_nlist->notifyRCutMatrixChange();
    }

bool HeyesMelroseUpdater::getEnabled(pybind11::tuple types)
    {
    if (pybind11::len(types) != 2)
        throw std::invalid_argument("expected a pair of particle type names");
    return m_range.enabled(m_range.typeIndex(types[0].cast<std::string>()),
                           m_range.typeIndex(types[1].cast<std::string>()));
    }

pybind11::list HeyesMelroseUpdater::getVirialTensor() const
    {
    pybind11::list out;
    for (double w : m_W)
        out.append(w);
    return out;
    }

pybind11::list HeyesMelroseUpdater::getStress()
    {
    const double V = m_volume > 0.0 ? m_volume : double(m_pdata->getGlobalBox().getVolume());
    pybind11::list out;
    for (double w : m_W)
        out.append(-w / V);
    return out;
    }

void HeyesMelroseUpdater::update(uint64_t timestep)
    {
    Updater::update(timestep);
    if (!(m_dt > 0.0))
        throw std::runtime_error("HeyesMelrose: the time step dt is not set");
    m_range.update([](double, double) { return 0.0; });
    m_nlist->compute(timestep);

    const unsigned int N = m_pdata->getN();
    std::vector<Vec3> corr(N);
    m_W.fill(0.0);
    double n_overlaps = 0.0;
    m_overlap_max = 0.0;
    const double zeta_per_radius = 6.0 * ::confsusp::kPi * m_viscosity;

        {
        ArrayHandle<Scalar4> h_pos(m_pdata->getPositions(),
                                   access_location::host,
                                   access_mode::read);
        ArrayHandle<Scalar> h_d(m_pdata->getDiameters(), access_location::host, access_mode::read);
        for_each_pair(
            m_pdata,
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
                const double a_i = 0.5 * double(h_d.data[i]);
                const double a_j = 0.5 * double(h_d.data[j]);
                const double contact = a_i + a_j;
                const double r2 = ::confsusp::dot(r_ij, r_ij);
                if (r2 >= contact * contact)
                    return;
                const double dist = std::sqrt(r2);
                const double delta = contact - dist;
                const ::confsusp::HeyesMelrose hm = ::confsusp::heyes_melrose(delta,
                                                                              zeta_per_radius * a_i,
                                                                              zeta_per_radius * a_j,
                                                                              m_dt);
                const Vec3 n = dist > 0.0 ? (1.0 / dist) * r_ij : Vec3 {0.0, 1.0, 0.0};
                corr[i] += hm.displacement_i * n;
                if (write_j)
                    corr[j] -= hm.displacement_j * n;
                const Vec3 f = hm.force * n;
                const double rv[3] = {r_ij.x, r_ij.y, r_ij.z};
                const double fv[3] = {f.x, f.y, f.z};
                for (int a = 0; a < 3; ++a)
                    for (int b = 0; b < 3; ++b)
                        m_W[3 * a + b] += weight * rv[a] * fv[b];
                n_overlaps += weight;
                m_overlap_max = std::max(m_overlap_max, delta);
            });
        }

        {
        ArrayHandle<Scalar4> h_pos(m_pdata->getPositions(),
                                   access_location::host,
                                   access_mode::readwrite);
        ArrayHandle<int3> h_image(m_pdata->getImages(), access_location::host, access_mode::readwrite);
        const BoxDim box = m_pdata->getBox();
        for (unsigned int i = 0; i < N; ++i)
            {
            if (corr[i].x == 0.0 && corr[i].y == 0.0 && corr[i].z == 0.0)
                continue;
            h_pos.data[i].x += Scalar(corr[i].x);
            h_pos.data[i].y += Scalar(corr[i].y);
            h_pos.data[i].z += Scalar(corr[i].z);
            box.wrap(h_pos.data[i], h_image.data[i]);
            }
        }

    reduce_tensor(m_sysdef, m_W.data(), 9);
    reduce_tensor(m_sysdef, &n_overlaps, 1);
#ifdef ENABLE_MPI
    if (m_sysdef->isDomainDecomposed())
        MPI_Allreduce(MPI_IN_PLACE,
                      &m_overlap_max,
                      1,
                      MPI_DOUBLE,
                      MPI_MAX,
                      m_exec_conf->getMPICommunicator());
#endif
    m_n_overlaps = static_cast<unsigned long>(std::lround(n_overlaps));
    }

namespace detail
    {
void export_HeyesMelroseUpdater(pybind11::module& m)
    {
    pybind11::class_<HeyesMelroseUpdater, Updater, std::shared_ptr<HeyesMelroseUpdater>>(
        m,
        "HeyesMelroseUpdater")
        .def(pybind11::init<std::shared_ptr<SystemDefinition>,
                            std::shared_ptr<Trigger>,
                            std::shared_ptr<md::NeighborList>>())
        .def_property("viscosity",
                      &HeyesMelroseUpdater::getViscosity,
                      &HeyesMelroseUpdater::setViscosity)
        .def_property("dt", &HeyesMelroseUpdater::getDt, &HeyesMelroseUpdater::setDt)
        .def("setEnabled", &HeyesMelroseUpdater::setEnabled)
        .def("getEnabled", &HeyesMelroseUpdater::getEnabled)
        .def("getVirialTensor", &HeyesMelroseUpdater::getVirialTensor)
        .def_property("volume", &HeyesMelroseUpdater::getVolume, &HeyesMelroseUpdater::setVolume)
        .def("getStress", &HeyesMelroseUpdater::getStress)
        .def("getNOverlaps", &HeyesMelroseUpdater::getNOverlaps)
        .def("getOverlapMax", &HeyesMelroseUpdater::getOverlapMax);
    }
    } // namespace detail

    } // namespace confsusp
    } // namespace hoomd
