//! \file state_hash.cc
//! \brief vdwdrop-state-hash: a hash of the full state after 300 steps of a 16 x 16 lattice, for
//! the default scheme and the variants that take other force-pass branches, to compare two builds
//! (two commits, or the lanes and the portable loops) bit for bit without Python.
#include "vdwdrop/BuildInfo.h"
#include "vdwdrop/Integrator.h"

#include <cmath>
#include <cstdio>
#include <cstring>

using namespace vdwdrop;

namespace {
//! FNV-1a over the bytes of n doubles.
void mix(std::uint64_t& h, const double* a, Index n)
{
    for (Index k = 0; k < n; ++k) {
        std::uint64_t bits;
        std::memcpy(&bits, a + k, sizeof bits);
        h = (h ^ bits) * 1099511628211ull;
    }
}
} // namespace

int main()
{
    const char* names[] = {"default", "plain", "delta", "symmetric_work", "unequal_masses", "kgc_mean"};
    std::printf("{\"pair_lanes\": \"%s\"", build_info().pair_lanes.c_str());
    for (int variant = 0; variant < 6; ++variant) {
        Drop d = Drop::lattice(16, 16, 0.75, 0.2, 1.0);
        for (Index i = 0; i < d.size(); ++i) {
            d.velocities()(i, 0) = 0.01 * std::sin(double(i));
            d.velocities()(i, 1) = 0.01 * std::cos(3.0 * double(i));
            if (variant == 4) d.mass()[i] = 1.0 + 0.1 * std::sin(double(i));
        }
        Parameters p;
        if (variant == 1) { // the uncorrected sums, no interface relaxation
            p.kgc = false;
            p.interface_relaxation = 0;
        }
        if (variant == 5) p.kgc_form = "mean";
        if (variant == 2) p.delta = 0.1;
        if (variant == 3) p.work = "symmetric";
        Integrator integ(d, p);
        integ.run(300);
        std::uint64_t h = 1469598103934665603ull;
        mix(h, integ.drop().positions().data(), 2 * d.size());
        mix(h, integ.drop().velocities().data(), 2 * d.size());
        mix(h, integ.drop().temperature().data(), d.size());
        mix(h, integ.drop().density().data(), d.size());
        std::printf(", \"%s\": \"%016llx\"", names[variant], static_cast<unsigned long long>(h));
    }
    std::printf("}\n");
}
