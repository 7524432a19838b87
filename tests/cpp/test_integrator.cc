//! Integrator checks in C++ alone: pair forces, momentum conservation, thread invariance.
#include "check.h"
#include "vdwdrop/Integrator.h"
#include "vdwdrop/Threads.h"

#include <cmath>

using namespace vdwdrop;

namespace {
Drop pair_at(double r)
{
    RowMatrixX2 x(2, 2);
    x << -0.5 * r, 0, 0.5 * r, 0;
    return Drop(x, RowMatrixX2::Zero(2, 2), VectorX::Constant(2, 0.2), VectorX::Ones(2), VectorX::Constant(2, 1.0));
}
} // namespace

TEST_CASE(two_particle_short_range_force_is_repulsive_and_antisymmetric)
{
    Drop d = pair_at(1.0);
    Parameters p;
    p.alpha = 0; // short-range terms only
    Integrator integ(d, p);
    const auto& a = integ.derivatives().acceleration;
    CHECK(a(0, 0) < 0); // particle 0 sits at -x: pushed further left
    CHECK_CLOSE(a(0, 0), -a(1, 0), 1e-14);
    CHECK_CLOSE(a(0, 1), 0.0, 1e-14);
}

TEST_CASE(two_particle_cohesive_force_is_attractive)
{
    Drop d = pair_at(3.5); // beyond 2h = 2.7, inside 2H = 5.4: cohesion only
    Integrator integ(d, Parameters());
    const auto& a = integ.derivatives().acceleration;
    CHECK(a(0, 0) > 0);
    CHECK_CLOSE(a(0, 0), -a(1, 0), 1e-14);
}

TEST_CASE(momentum_conserved_and_thread_count_invariant)
{
    auto run = [](int threads) {
        set_num_threads(threads);
        Drop d = Drop::lattice(12, 12, 0.75, 0.2, 1.0);
        for (Index i = 0; i < d.size(); ++i) d.velocities()(i, 0) = 0.01 * std::sin(double(i));
        d.velocities().col(0).array() -= d.velocities().col(0).mean();
        Integrator integ(d, Parameters());
        integ.run(100);
        return std::make_pair(d.positions(), integ.momentum());
    };
    const auto one = run(1);
    const auto two = run(2);
    CHECK(one.first == two.first);
    CHECK_CLOSE(one.second.norm(), 0.0, 1e-11);
}

TEST_CASE(pair_virial_sums_to_position_times_force)
{
    // For pair forces F_ij = -F_ji, sum_i 1/2 sum_j x_ij (x) F_ij = sum_i x_i (x) F_i exactly; with KGC
    // on and a velocity field every term (pressure, viscous stress, cohesion) is in F.
    Drop d = Drop::lattice(14, 14, 0.75, 0.2, 1.0);
    for (Index i = 0; i < d.size(); ++i) {
        d.positions()(i, 0) += 0.05 * std::sin(3.0 * double(i));
        d.positions()(i, 1) += 0.05 * std::cos(5.0 * double(i));
        d.velocities()(i, 0) = 0.02 * std::sin(double(i));
        d.velocities()(i, 1) = 0.01 * std::cos(2.0 * double(i));
    }
    Integrator integ(d, Parameters());
    const std::vector<Mat2> W = integ.pair_virial();
    Mat2 sum = Mat2::Zero(), ref = Mat2::Zero();
    const auto& a = integ.derivatives().acceleration;
    for (Index i = 0; i < d.size(); ++i) {
        sum += W[static_cast<std::size_t>(i)];
        ref += d.mass()[i] * d.positions().row(i).transpose() * a.row(i);
    }
    CHECK(ref.norm() > 1.0);
    CHECK_CLOSE((sum - ref).norm(), 0.0, 1e-10 * ref.norm());
    CHECK_THROWS(integ.pressure_across(Vec2(0, 0), Vec2(0, 0), 1.0), std::invalid_argument);
    CHECK_THROWS(integ.pressure_across(Vec2(0, 0), Vec2(0, 1), 0.0), std::invalid_argument);
}

namespace {
//! A jittered 12 x 12 lattice with a velocity field and uneven temperatures, at uniform density.
Drop stirred_lattice()
{
    Drop lat = Drop::lattice(12, 12, 0.75, 0.2, 1.0);
    const Index n = lat.size();
    RowMatrixX2 x = lat.positions(), u(n, 2);
    VectorX T(n);
    for (Index i = 0; i < n; ++i) {
        x(i, 0) += 0.05 * std::sin(3.0 * double(i));
        x(i, 1) += 0.05 * std::cos(5.0 * double(i));
        u(i, 0) = 0.02 * std::sin(double(i));
        u(i, 1) = 0.01 * std::cos(2.0 * double(i));
        T[i] = 0.2 + 0.02 * std::sin(7.0 * double(i));
    }
    return Drop(x, u, T, VectorX::Ones(n), VectorX::Constant(n, 1.0 / (0.75 * 0.75)));
}

//! |sum_i m_i x_i x a_i| over sum_i m_i |x_i| |a_i|: the pair terms' net torque, relative.
double relative_torque(Integrator& integ, const Drop& d)
{
    const auto& a = integ.derivatives().acceleration;
    double torque = 0, scale = 0;
    for (Index i = 0; i < d.size(); ++i) {
        const double xi = d.positions()(i, 0), yi = d.positions()(i, 1);
        torque += d.mass()[i] * (xi * a(i, 1) - yi * a(i, 0));
        scale += d.mass()[i] * std::hypot(xi, yi) * std::hypot(a(i, 0), a(i, 1));
    }
    return std::abs(torque) / scale;
}
} // namespace

TEST_CASE(variational_kgc_exerts_no_torque_where_fully_corrected)
{
    // With every particle fully corrected (L_i A_i = I) and a uniform density, the variational
    // form's torque, from sum_i P_i L_i sum_j m_j grad_i W_ij (x) x_ij = -rho sum_i P_i, vanishes for the
    // viscous stress too; the mean form's (L_i + L_j)/2 does not cancel so.
    Parameters p;
    p.kgc = true;
    p.kgc_none = 0;
    p.kgc_full = 1e-9;
    p.kgc_form = "variational";
    Drop d = stirred_lattice();
    Integrator variational(d, p);
    const double t_variational = relative_torque(variational, d);
    p.kgc_form = "mean";
    Drop e = stirred_lattice();
    Integrator mean(e, p);
    const double t_mean = relative_torque(mean, e);
    CHECK(t_variational < 1e-12);
    CHECK(t_mean > 1e3 * t_variational);
    CHECK(t_mean > 1e-6);
}

TEST_CASE(variational_kgc_pair_virial_and_momentum)
{
    // The pair virial evaluates the force pass's pair force (P_i L_i + P_j L_j) grad_i W_ij, and
    // that pair force is antisymmetric: sum_i m_i a_i = 0.
    Parameters p;
    p.kgc = true;
    p.kgc_form = "variational";
    Drop d = stirred_lattice();
    Integrator integ(d, p);
    const std::vector<Mat2> W = integ.pair_virial();
    Mat2 sum = Mat2::Zero(), ref = Mat2::Zero();
    Vec2 momentum_rate = Vec2::Zero();
    const auto& a = integ.derivatives().acceleration;
    for (Index i = 0; i < d.size(); ++i) {
        sum += W[static_cast<std::size_t>(i)];
        ref += d.mass()[i] * d.positions().row(i).transpose() * a.row(i);
        momentum_rate += d.mass()[i] * a.row(i).transpose();
    }
    CHECK(ref.norm() > 1.0);
    CHECK_CLOSE((sum - ref).norm(), 0.0, 1e-10 * ref.norm());
    CHECK_CLOSE(momentum_rate.norm(), 0.0, 1e-11);
}

TEST_MAIN()
