//! \file check.h
//! \brief A minimal test harness: CHECK records failures, main returns their count.
#pragma once

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace check {
inline int& failures()
{
    static int n = 0;
    return n;
}
inline std::vector<std::pair<std::string, std::function<void()>>>& registry()
{
    static std::vector<std::pair<std::string, std::function<void()>>> r;
    return r;
}
struct Register {
    Register(const char* name, std::function<void()> f) { registry().emplace_back(name, std::move(f)); }
};
inline int run_all()
{
    int failed_tests = 0;
    for (auto& [name, f] : registry()) {
        const int before = failures();
        try {
            f();
        } catch (const std::exception& e) {
            std::printf("  unexpected exception: %s\n", e.what());
            ++failures();
        }
        const bool ok = failures() == before;
        failed_tests += ok ? 0 : 1;
        std::printf("%s %s\n", ok ? "PASS" : "FAIL", name.c_str());
    }
    std::printf("%zu passed, %d failed\n", registry().size() - static_cast<std::size_t>(failed_tests), failed_tests);
    return failed_tests == 0 ? 0 : 1;
}
} // namespace check

#define TEST_CASE(name)                                                                                     \
    static void name();                                                                                     \
    static check::Register name##_reg(#name, name);                                                         \
    static void name()

#define CHECK(cond)                                                                                         \
    do {                                                                                                    \
        if (!(cond)) {                                                                                      \
            std::printf("  %s:%d: CHECK(%s) failed\n", __FILE__, __LINE__, #cond);                        \
            ++check::failures();                                                                            \
        }                                                                                                   \
    } while (0)

#define CHECK_CLOSE(a, b, tol)                                                                              \
    do {                                                                                                    \
        const double va_ = (a), vb_ = (b);                                                                  \
        if (!(std::abs(va_ - vb_) <= (tol))) {                                                              \
            std::printf("  %s:%d: |%s - %s| = |%.17g - %.17g| > %g\n", __FILE__, __LINE__, #a, #b, va_, vb_, \
                        double(tol));                                                                       \
            ++check::failures();                                                                            \
        }                                                                                                   \
    } while (0)

#define CHECK_THROWS(expr, type)                                                                            \
    do {                                                                                                    \
        bool thrown_ = false;                                                                               \
        try {                                                                                               \
            expr;                                                                                           \
        } catch (const type&) {                                                                             \
            thrown_ = true;                                                                                 \
        }                                                                                                   \
        if (!thrown_) {                                                                                     \
            std::printf("  %s:%d: %s did not throw %s\n", __FILE__, __LINE__, #expr, #type);               \
            ++check::failures();                                                                            \
        }                                                                                                   \
    } while (0)

#define TEST_MAIN()                                                                                         \
    int main() { return check::run_all(); }
