//! Kernel normalisation, first moment, derivative and continuity (physics.md section 9).
#include "check.h"
#include "vdwdrop/Kernel.h"
#include "vdwdrop/PairLanes.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

#include <stdexcept>

using vdwdrop::Kernel;

namespace {
const char* all_kernels[] = {"hyperbolic", "cubic", "wendland_c2"};

// Midpoint rule on a fine 2D grid covering the support, offset from the kernel's centre by
// (0.37 d, 0.21 d) so that the grid has no symmetry that would cancel the first moment by itself.
void moments(const Kernel& k, double& m0, double& mx, double& my)
{
    const int n = 802;
    const double L = k.support();
    const double d = 2 * L / (n - 1);
    m0 = mx = my = 0;
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
            const double x = -L + (a + 0.37) * d, y = -L + (b + 0.21) * d;
            const double w = k.w(std::sqrt(x * x + y * y)) * d * d;
            m0 += w;
            mx += x * w;
            my += y * w;
        }
}
} // namespace

TEST_CASE(kernel_integrates_to_one_with_zero_first_moment)
{
    for (const char* name : all_kernels)
        for (double h : {0.5, 1.35, 2.7}) {
            Kernel k(name, h);
            double m0, mx, my;
            moments(k, m0, mx, my);
            // Measured: |m0 - 1| <= 6.2e-10, |first moment| / h <= 1.1e-11 (the hyperbolic kernel's cusp).
            CHECK_CLOSE(m0, 1.0, 5e-9);
            CHECK_CLOSE(mx / h, 0.0, 1e-10);
            CHECK_CLOSE(my / h, 0.0, 1e-10);
        }
}

TEST_CASE(derivative_matches_finite_difference)
{
    for (const char* name : all_kernels) {
        Kernel k(name, 1.35);
        for (double r = 0.01; r < k.support() - 0.01; r += 0.0137) {
            const double e = 1e-6;
            const double fd = (k.w(r + e) - k.w(r - e)) / (2 * e);
            CHECK_CLOSE(k.dwdr(r), fd, 1e-7);
        }
    }
}

TEST_CASE(value_and_derivative_continuous_at_branch_points)
{
    for (const char* name : all_kernels) {
        const double h = 1.35;
        Kernel k(name, h);
        for (double R : {1.0, 2.0}) {
            const double r = R * h, e = 1e-10;
            CHECK_CLOSE(k.w(r - e), k.w(r + e), 1e-8);
            CHECK_CLOSE(k.dwdr(r - e), k.dwdr(r + e), 1e-8);
        }
        CHECK(k.w(2 * h) == 0.0);
        CHECK(k.dwdr(2 * h) == 0.0);
        CHECK(k.w(5 * h) == 0.0);
    }
}

TEST_CASE(hyperbolic_second_derivative_non_negative)
{
    Kernel k("hyperbolic", 1.35);
    for (double r = 0.0; r < k.support() - 1e-3; r += 1e-3) {
        const double e = 1e-5;
        CHECK((k.dwdr(r + e) - k.dwdr(r)) / e >= -1e-9);
    }
    CHECK(k.dwdr(0.0) < 0.0); // the hyperbolic kernel keeps repelling down to r = 0
}

TEST_CASE(bad_kernel_arguments_throw)
{
    CHECK_THROWS(Kernel("gaussian", 1.0), std::invalid_argument);
    CHECK_THROWS(Kernel("cubic", 0.0), std::invalid_argument);
    CHECK_THROWS(Kernel("cubic", -1.0), std::invalid_argument);
    CHECK(Kernel("cubic_spline", 1.0).name() == "cubic");
    CHECK(Kernel("hyperbolic", 1.5).support() == 3.0);
}

#ifdef VDWDROP_PAIR_LANES
#ifdef VDWDROP_LANES_AVX512
namespace {
std::int64_t ulps_apart(double a, double b)
{
    std::int64_t ia, ib;
    std::memcpy(&ia, &a, sizeof ia);
    std::memcpy(&ib, &b, sizeof ib);
    return ia > ib ? ia - ib : ib - ia;
}
} // namespace

//! The largest distance in ulp between a lane function and the correctly rounded `exact`, over
//! 200 000 eight-lane vectors of values 10^(-12 ... 12).
template <class Lane, class Exact> std::int64_t worst_ulps(Lane lane, Exact exact, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> exponent(-12, 12);
    std::int64_t worst = 0;
    for (int n = 0; n < 200000; ++n) {
        double s[8], y[8];
        for (double& v : s) v = std::pow(10.0, exponent(rng));
        vdwdrop::lanes::store(y, lane(vdwdrop::lanes::load(s)));
        for (int k = 0; k < 8; ++k) worst = std::max(worst, ulps_apart(y[k], exact(s[k])));
    }
    return worst;
}
#endif

//! The largest relative error of a lane function against `exact`, over 200 000 eight-lane
//! vectors of values 10^(-12 ... 12).
template <class Lane, class Exact> double worst_relative(Lane lane, Exact exact, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> exponent(-12, 12);
    double worst = 0;
    for (int n = 0; n < 200000; ++n) {
        double s[8], y[8];
        for (double& v : s) v = std::pow(10.0, exponent(rng));
        vdwdrop::lanes::store(y, lane(vdwdrop::lanes::load(s)));
        for (int k = 0; k < 8; ++k) {
            const double e = std::abs(y[k] / exact(s[k]) - 1);
            if (!(e <= worst)) worst = e; // a NaN counts as the worst
        }
    }
    return worst;
}

TEST_CASE(lane_inverse_sqrt_within_3e13)
{
    // The pair pass's 1/r (PairLanes.h) against 1 / sqrt(s), over the range of squared pair
    // distances and beyond: with AVX2 a relative error below 3e-13 for any estimate within the
    // documented 1.5 2^-12 (measured 5.7e-14 on the AMD EPYC), within 2 ulp with AVX-512; finite
    // for s = 0.
    const auto lane = [](vdwdrop::lanes::V s) { return vdwdrop::lanes::inverse_sqrt(s); };
    const auto exact = [](double s) { return 1 / std::sqrt(s); };
    CHECK(worst_relative(lane, exact, 7) < 3e-13);
#ifdef VDWDROP_LANES_AVX512
    CHECK(worst_ulps(lane, exact, 7) <= 2);
#endif
    double zero[8] = {}, y[8];
    vdwdrop::lanes::store(y, vdwdrop::lanes::inverse_sqrt(vdwdrop::lanes::load(zero)));
    CHECK(std::isfinite(y[0]) && std::isfinite(y[7]) && 0.0 * y[0] == 0.0);
}

TEST_CASE(lane_reciprocal_within_1e13)
{
    // The heat term's 1/(r^2 + eps h^2) (PairLanes.h) against 1/d: relative error below 1e-13
    // (measured 3.4e-14 on the AMD EPYC), within 2 ulp with AVX-512.
    const auto lane = [](vdwdrop::lanes::V d) { return vdwdrop::lanes::reciprocal(d); };
    const auto exact = [](double d) { return 1 / d; };
    CHECK(worst_relative(lane, exact, 11) < 1e-13);
#ifdef VDWDROP_LANES_AVX512
    CHECK(worst_ulps(lane, exact, 11) <= 2);
#endif
}

template <vdwdrop::KernelType K> void check_lane_shape()
{
    // The lanes' f(R) and f'(R) against KernelShape<K> (Kernel.h): the same polynomials with other
    // roundings, so within a few ulp of the shape's scale (f(0) = 6, 1 or 1).
    using vdwdrop::KernelShape;
    double worst = 0;
    for (double R0 = 0; R0 < 2.2; R0 += 8 * 1.37e-3) {
        double R[8], f[8], df[8];
        for (int k = 0; k < 8; ++k) R[k] = R0 + k * 1.37e-3;
        vdwdrop::lanes::store(f, vdwdrop::lanes::Shape<K>::f(vdwdrop::lanes::load(R)));
        vdwdrop::lanes::store(df, vdwdrop::lanes::Shape<K>::df(vdwdrop::lanes::load(R)));
        for (int k = 0; k < 8; ++k) {
            for (const double e : {std::abs(f[k] - KernelShape<K>::f(R[k])), std::abs(df[k] - KernelShape<K>::df(R[k]))})
                if (!(e <= worst)) worst = e; // a NaN counts as the worst
            if (R[k] >= 2) CHECK(f[k] == 0.0 && df[k] == 0.0);
        }
    }
    CHECK(worst < 1e-14);
}

TEST_CASE(lane_kernel_shapes_match_the_scalar_shapes)
{
    check_lane_shape<vdwdrop::KernelType::Hyperbolic>();
    check_lane_shape<vdwdrop::KernelType::CubicSpline>();
    check_lane_shape<vdwdrop::KernelType::WendlandC2>();
}

template <vdwdrop::KernelType K> double lane_gradient_factor_error(double h)
{
    // The lanes' f'(R)/r from r^2 and 1/r against KernelShape<K>::df(r/h)/r, times r: the error
    // against the shape's scale |f'| <= 6, over r in (0, 2.2h) on both sides of R = 1 and 2.
    using vdwdrop::KernelShape;
    double worst = 0;
    for (double r0 = 1e-3 * h; r0 < 2.2 * h; r0 += 8 * 1.37e-3 * h) {
        double r2[8], y[8];
        for (int k = 0; k < 8; ++k) r2[k] = (r0 + k * 1.37e-3 * h) * (r0 + k * 1.37e-3 * h);
        const vdwdrop::lanes::V s = vdwdrop::lanes::load(r2);
        vdwdrop::lanes::store(y, vdwdrop::lanes::Shape<K>::df_over_r(s, vdwdrop::lanes::inverse_sqrt(s), 1 / h));
        for (int k = 0; k < 8; ++k) {
            const double r = std::sqrt(r2[k]);
            const double e = std::abs(y[k] - KernelShape<K>::df(r / h) / r) * r;
            if (!(e <= worst)) worst = e; // a NaN counts as the worst
            if (r >= 2 * h * (1 + 1e-15)) CHECK(y[k] == 0.0);
        }
    }
    return worst;
}

TEST_CASE(lane_gradient_factor_matches_the_scalar_shape)
{
    // With AVX-512 1/r is within 2 ulp (measured errors <= 6.8e-15); with AVX2 within a relative
    // 3e-13, times the scale of the outer forms' terms (24, 6, 1): bounds 7.2e-12, 1.8e-12 and
    // 3e-13 (measured on the AMD EPYC, here <= 5.3e-13, 1.3e-13, 4.6e-14; over 2 million random r
    // 1.2e-12, 3.2e-13, 7.1e-14).
#ifdef VDWDROP_LANES_AVX512
    const double bound[3] = {2e-14, 2e-14, 2e-14};
#else
    const double bound[3] = {7.2e-12, 1.8e-12, 3e-13};
#endif
    for (double h : {1.35, 2.7, 0.4}) {
        CHECK(lane_gradient_factor_error<vdwdrop::KernelType::Hyperbolic>(h) < bound[0]);
        CHECK(lane_gradient_factor_error<vdwdrop::KernelType::CubicSpline>(h) < bound[1]);
        CHECK(lane_gradient_factor_error<vdwdrop::KernelType::WendlandC2>(h) < bound[2]);
    }
}
#endif

TEST_MAIN()
