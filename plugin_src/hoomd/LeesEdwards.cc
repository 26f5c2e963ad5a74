// Implementation of the Lees-Edwards integration method (see LeesEdwards.h).
#include "LeesEdwards.h"

#include <hoomd/VectorMath.h>

#include <cmath>
#include <stdexcept>

namespace hoomd
    {
namespace confsusp
    {

SphereVerlet::SphereVerlet(std::shared_ptr<SystemDefinition> sysdef,
                           std::shared_ptr<ParticleGroup> group)
    : md::IntegrationMethodTwoStep(sysdef, group)
    {
    }

void SphereVerlet::setImplicitSqueeze(std::shared_ptr<LubricationForce> force, double rtol)
    {
    if (m_squeeze) // the previous force evaluates its squeeze again
        m_squeeze->force->setImplicitSqueeze(false);
    m_squeeze.reset();
    if (!force)
        return;
    m_squeeze = std::make_unique<ImplicitSqueeze>(m_sysdef, m_group, force, rtol);
    }

LeesEdwards::LeesEdwards(std::shared_ptr<SystemDefinition> sysdef,
                         std::shared_ptr<ParticleGroup> group,
                         uint64_t t0)
    : SphereVerlet(sysdef, group),
      t0_step(t0)
    {
    }

double LeesEdwards::strain(uint64_t step) const
    {
    const double t = time(step);
    return initial_strain + strain_amplitude * std::sin(omega * t) + shear_rate * t;
    }

double LeesEdwards::shearRate(uint64_t step) const
    {
    const double t = time(step);
    return strain_amplitude * omega * std::cos(omega * t) + shear_rate;
    }

void LeesEdwards::applyStrain(uint64_t step)
    {
    BoxDim box = m_pdata->getGlobalBox();
    const double Lx = double(box.getL().x), Ly = double(box.getL().y);
    double offset = strain(step) * Ly;
    offset -= Lx * std::floor(offset / Lx + 0.5);
    const Scalar tilt = Scalar(offset / Ly);
    if (box.getTiltFactorXY() != tilt)
        {
        box.setTiltFactors(tilt, box.getTiltFactorXZ(), box.getTiltFactorYZ());
        m_pdata->setGlobalBox(box);
        }
    const double rate = shearRate(step);
    for (const auto& force : m_targets)
        force->setImageShearRate(rate);
    }

namespace
    {
/// Space-frame angular momentum from HOOMD-blue's conjugate quaternion p = 2 q (0, L_body).
/// With L = q L_body q*, p = 2 q (0, L_body) = 2 (0, L) q, so L = (p q*).v / 2: one
/// quaternion product instead of two and a rotation.
vec3<Scalar> space_angular_momentum(const quat<Scalar>& q, const quat<Scalar>& p)
    {
    return Scalar(0.5) * (p * conj(q)).v;
    }

/// HOOMD-blue's conjugate quaternion of a space-frame angular momentum L.
quat<Scalar> conjugate_momentum(const quat<Scalar>& q, const vec3<Scalar>& L)
    {
    return Scalar(2) * quat<Scalar>(Scalar(0), L) * q;
    }

void check_isotropic(const Scalar3& I)
    {
    if (I.x != I.y || I.y != I.z)
        throw std::runtime_error("LeesEdwards integrates spheres: every particle needs an "
                                 "isotropic moment of inertia (Ixx = Iyy = Izz)");
    }
    } // namespace

void SphereVerlet::integrateStepOne(uint64_t timestep)
    {
    beginStep(timestep);
    const unsigned int n = m_group->getNumMembers();
    const Scalar dt = m_deltaT;
    // the global box: under MPI a crossing of the global y faces must happen here, where the
    // velocity is shifted, not in the migration that follows (the domain box does not wrap)
    const BoxDim box = m_pdata->getGlobalBox();
    const double jump = velocityJump(timestep);
        {
        ArrayHandle<Scalar4> h_vel(m_pdata->getVelocities(),
                                   access_location::host,
                                   access_mode::readwrite);
        ArrayHandle<Scalar3> h_accel(m_pdata->getAccelerations(),
                                     access_location::host,
                                     access_mode::read);
        for (unsigned int k = 0; k < n; ++k)
            {
            const unsigned int i = m_group->getMemberIndex(k);
            Scalar4& v = h_vel.data[i];
            v.x += Scalar(0.5) * h_accel.data[i].x * dt;
            v.y += Scalar(0.5) * h_accel.data[i].y * dt;
            v.z += Scalar(0.5) * h_accel.data[i].z * dt;
            }
        }
    if (m_squeeze)
        m_squeeze->kick(0.5 * double(dt), false);
        {
        ArrayHandle<Scalar4> h_pos(m_pdata->getPositions(),
                                   access_location::host,
                                   access_mode::readwrite);
        ArrayHandle<Scalar4> h_vel(m_pdata->getVelocities(),
                                   access_location::host,
                                   access_mode::readwrite);
        ArrayHandle<int3> h_image(m_pdata->getImages(),
                                  access_location::host,
                                  access_mode::readwrite);
        for (unsigned int k = 0; k < n; ++k)
            {
            const unsigned int i = m_group->getMemberIndex(k);
            Scalar4& v = h_vel.data[i];
            h_pos.data[i].x += v.x * dt;
            h_pos.data[i].y += v.y * dt;
            h_pos.data[i].z += v.z * dt;
            const int image_y = h_image.data[i].y;
            box.wrap(h_pos.data[i], h_image.data[i]);
            // a crossing of the y faces of a sheared box: the particle now moves relative to
            // the neighbouring copy of the box, whose x velocity differs by gammadot Ly
            const int crossed = h_image.data[i].y - image_y;
            if (crossed != 0)
                v.x -= Scalar(crossed * jump);
            }
        }
    if (m_aniso)
        kickSpins(true);
    }

void SphereVerlet::integrateStepTwo(uint64_t)
    {
    const unsigned int n = m_group->getNumMembers();
    const Scalar dt = m_deltaT;
        {
        ArrayHandle<Scalar4> h_vel(m_pdata->getVelocities(),
                                   access_location::host,
                                   access_mode::readwrite);
        ArrayHandle<Scalar3> h_accel(m_pdata->getAccelerations(),
                                     access_location::host,
                                     access_mode::readwrite);
        ArrayHandle<Scalar4> h_force(m_pdata->getNetForce(),
                                     access_location::host,
                                     access_mode::read);
        for (unsigned int k = 0; k < n; ++k)
            {
            const unsigned int i = m_group->getMemberIndex(k);
            Scalar4& v = h_vel.data[i];
            const Scalar inv_m = Scalar(1) / v.w;
            Scalar3& a = h_accel.data[i];
            a.x = h_force.data[i].x * inv_m;
            a.y = h_force.data[i].y * inv_m;
            a.z = h_force.data[i].z * inv_m;
            v.x += Scalar(0.5) * a.x * dt;
            v.y += Scalar(0.5) * a.y * dt;
            v.z += Scalar(0.5) * a.z * dt;
            }
        }
    if (m_squeeze)
        m_squeeze->kick(0.5 * double(dt), true);
    if (m_aniso)
        kickSpins(false);
    }

void SphereVerlet::kickSpins(bool turn)
    {
    // half a kick of the torque on the space-frame angular momentum; in the first half
    // step also the free rotation, which for an isotropic sphere keeps L and turns the
    // orientation by omega dt about omega
    const unsigned int n = m_group->getNumMembers();
    const Scalar dt = m_deltaT;
    ArrayHandle<Scalar4> h_q(m_pdata->getOrientationArray(),
                             access_location::host,
                             access_mode::readwrite);
    ArrayHandle<Scalar4> h_p(m_pdata->getAngularMomentumArray(),
                             access_location::host,
                             access_mode::readwrite);
    ArrayHandle<Scalar4> h_torque(m_pdata->getNetTorqueArray(),
                                  access_location::host,
                                  access_mode::read);
    ArrayHandle<Scalar3> h_I(m_pdata->getMomentsOfInertiaArray(),
                             access_location::host,
                             access_mode::read);
    for (unsigned int k = 0; k < n; ++k)
        {
        const unsigned int i = m_group->getMemberIndex(k);
        const Scalar3 I = h_I.data[i];
        if (I.x == Scalar(0) && I.y == Scalar(0) && I.z == Scalar(0))
            continue; // no rotational degrees of freedom
        check_isotropic(I);
        quat<Scalar> q(h_q.data[i]);
        vec3<Scalar> L = space_angular_momentum(q, quat<Scalar>(h_p.data[i]));
        L += Scalar(0.5) * dt * vec3<Scalar>(h_torque.data[i]);
        const vec3<Scalar> w = L / I.x;
        const Scalar angle = std::sqrt(dot(w, w)) * dt;
        if (turn && angle > Scalar(0))
            {
            const vec3<Scalar> axis = w * (dt / angle);
            const quat<Scalar> rotation(std::cos(Scalar(0.5) * angle),
                                        std::sin(Scalar(0.5) * angle) * axis);
            q = rotation * q;
            q = q * (Scalar(1) / std::sqrt(norm2(q)));
            h_q.data[i] = quat_to_scalar4(q);
            }
        h_p.data[i] = quat_to_scalar4(conjugate_momentum(q, L));
        }
    }

namespace detail
    {
void export_LeesEdwards(pybind11::module& m)
    {
    pybind11::class_<SphereVerlet,
                     md::IntegrationMethodTwoStep,
                     std::shared_ptr<SphereVerlet>>(m, "SphereVerlet")
        .def(pybind11::init<std::shared_ptr<SystemDefinition>, std::shared_ptr<ParticleGroup>>())
        .def("setImplicitSqueeze", &SphereVerlet::setImplicitSqueeze)
        .def("hasImplicitSqueeze", &SphereVerlet::hasImplicitSqueeze)
        .def("getSqueezeIterations", &SphereVerlet::getSqueezeIterations)
        .def("getSqueezeMaxIterations", &SphereVerlet::getSqueezeMaxIterations);
    pybind11::class_<LeesEdwards, SphereVerlet, std::shared_ptr<LeesEdwards>>(m, "LeesEdwards")
        .def(pybind11::init<std::shared_ptr<SystemDefinition>,
                            std::shared_ptr<ParticleGroup>,
                            uint64_t>())
        .def_readwrite("initial_strain", &LeesEdwards::initial_strain)
        .def_readwrite("strain_amplitude", &LeesEdwards::strain_amplitude)
        .def_readwrite("omega", &LeesEdwards::omega)
        .def_readwrite("shear_rate", &LeesEdwards::shear_rate)
        .def_readwrite("t0_step", &LeesEdwards::t0_step)
        .def("strain", &LeesEdwards::strain)
        .def("shearRate", &LeesEdwards::shearRate)
        .def("applyStrain", &LeesEdwards::applyStrain)
        .def("addImageShearTarget", &LeesEdwards::addImageShearTarget);
    }
    } // namespace detail

    } // namespace confsusp
    } // namespace hoomd
