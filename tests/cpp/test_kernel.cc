//! Kernel normalisation, first moment, derivative and continuity (physics.md section 9).
#include "check.h"
#include "vdwdrop/Kernel.h"

#include <stdexcept>

using vdwdrop::Kernel;

namespace {
const char* all_kernels[] = {"hyperbolic", "cubic", "wendland_c2"};

// Midpoint rule on a fine 2D grid covering the support.
void moments(const Kernel& k, double& m0, double& mx)
{
    const int n = 801;
    const double L = k.support();
    const double d = 2 * L / n;
    m0 = mx = 0;
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
            const double x = -L + (a + 0.5) * d, y = -L + (b + 0.5) * d;
            const double w = k.w(std::sqrt(x * x + y * y)) * d * d;
            m0 += w;
            mx += x * w;
        }
}
} // namespace

TEST_CASE(kernel_integrates_to_one_with_zero_first_moment)
{
    for (const char* name : all_kernels)
        for (double h : {0.5, 1.35, 2.7}) {
            Kernel k(name, h);
            double m0, mx;
            moments(k, m0, mx);
            CHECK_CLOSE(m0, 1.0, 1e-4);
            CHECK_CLOSE(mx, 0.0, 1e-10);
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

TEST_MAIN()
