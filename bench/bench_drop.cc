//! \file bench_drop.cc
//! \brief vdwdrop-bench: times the neighbour search, density summation and full integrator steps
//! on an equilibrium-like lattice disc and prints one JSON line.
#include "vdwdrop/BuildInfo.h"
#include "vdwdrop/CellList.h"
#include "vdwdrop/H5Writer.h"
#include "vdwdrop/Integrator.h"
#include "vdwdrop/Kernel.h"
#include "vdwdrop/Threads.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

using namespace vdwdrop;

namespace {

struct Options {
    Index particles = 2500;
    int threads = 0; // 0: the OpenMP default
    Index steps = 200;
    int repetitions = 20;
    std::string kernel = "hyperbolic";
    std::string output;       // run file to write (empty: timing only)
    Real aspect_ratio = 4.0;  // shear of the written run
    Index sample_every = 20;  // steps between time-series samples
    Index frame_every = 1000; // steps between frames
    Real skin = Parameters().skin; // Verlet-list skin of the timed steps
    int cohesive_every = 1;        // multiple time stepping of the cohesive force
    std::optional<Real> short_skin; // skin of the short Verlet list (unset: the default)
    std::string index_order = "radius"; // particle indices of the disc: by radius, or row by row
    std::string scheme = "default";     // the timed steps' scheme: the defaults, or the plain sums
};

[[noreturn]] void usage(int code)
{
    std::printf(
        "usage: vdwdrop-bench [--particles N] [--threads N] [--steps K] [--repetitions R] [--kernel NAME]\n"
        "                     [--skin S] [--short-skin S] [--cohesive-every K] [--index-order radius|rows]\n"
        "                     [--scheme default|plain]\n"
        "                     [--output RUN.h5 [--aspect-ratio L] [--sample-every S] [--frame-every F]]\n"
        "Times neighbour build, density summation (h and H), a bare distance+dW/dr sweep and K full\n"
        "integrator steps of an N-particle lattice disc at the liquid density; prints one JSON line.\n"
        "The disc's particles are indexed by distance from its centre (radius, the default) or row by\n"
        "row, as Drop.lattice indexes a real drop (rows). --scheme plain times the steps without KGC\n"
        "and without the interface relaxation (the default: both on).\n"
        "With --output, also shears the disc to aspect ratio L, runs K steps and writes the run file\n"
        "(schema vdwdrop-run/1, as `vdwdrop run` writes) with samples every S and frames every F steps.\n");
    std::exit(code);
}

long parse_long(const char* flag, const char* value, long min)
{
    char* end = nullptr;
    const long v = std::strtol(value, &end, 10);
    if (!end || *end || v < min) {
        std::fprintf(stderr, "vdwdrop-bench: %s needs an integer >= %ld, got '%s'\n", flag, min, value);
        std::exit(2);
    }
    return v;
}

double parse_double(const char* flag, const char* value, double min, bool strict)
{
    char* end = nullptr;
    const double v = std::strtod(value, &end);
    if (!end || *end || !(strict ? v > min : v >= min)) {
        std::fprintf(stderr, "vdwdrop-bench: %s needs a number %s %g, got '%s'\n", flag, strict ? ">" : ">=", min, value);
        std::exit(2);
    }
    return v;
}

Options parse(int argc, char** argv)
{
    Options o;
    for (int a = 1; a < argc; ++a) {
        const std::string f = argv[a];
        if (f == "-h" || f == "--help") usage(0);
        if (a + 1 >= argc) {
            std::fprintf(stderr, "vdwdrop-bench: %s needs a value\n", f.c_str());
            std::exit(2);
        }
        const char* v = argv[++a];
        if (f == "--particles") o.particles = parse_long("--particles", v, 1);
        else if (f == "--threads") o.threads = int(parse_long("--threads", v, 1));
        else if (f == "--steps") o.steps = parse_long("--steps", v, 0);
        else if (f == "--repetitions") o.repetitions = int(parse_long("--repetitions", v, 1));
        else if (f == "--kernel") o.kernel = v;
        else if (f == "--index-order") {
            o.index_order = v;
            if (o.index_order != "radius" && o.index_order != "rows") {
                std::fprintf(stderr, "vdwdrop-bench: --index-order needs radius or rows, got '%s'\n", v);
                std::exit(2);
            }
        }
        else if (f == "--scheme") {
            o.scheme = v;
            if (o.scheme != "default" && o.scheme != "plain") {
                std::fprintf(stderr, "vdwdrop-bench: --scheme needs default or plain, got '%s'\n", v);
                std::exit(2);
            }
        }
        else if (f == "--output") o.output = v;
        else if (f == "--aspect-ratio") o.aspect_ratio = parse_double("--aspect-ratio", v, 0, true);
        else if (f == "--skin") o.skin = parse_double("--skin", v, 0, false);
        else if (f == "--short-skin") o.short_skin = parse_double("--short-skin", v, 0, false);
        else if (f == "--cohesive-every") o.cohesive_every = int(parse_long("--cohesive-every", v, 1));
        else if (f == "--sample-every") o.sample_every = parse_long("--sample-every", v, 1);
        else if (f == "--frame-every") o.frame_every = parse_long("--frame-every", v, 1);
        else {
            std::fprintf(stderr, "vdwdrop-bench: unknown option %s\n", f.c_str());
            usage(2);
        }
    }
    return o;
}

//! The N lattice points nearest the origin, spacing set by the vdW liquid density at T = 0.2,
//! indexed by distance from the origin or (rows) by y, then x.
Drop lattice_disc(Index n, Real density, const std::string& index_order)
{
    const Real d = std::sqrt(1.0 / density);
    const Index side = static_cast<Index>(std::ceil(std::sqrt(double(n) / 3.14159265358979) * 2 + 4));
    std::vector<std::pair<Real, Vec2>> pts;
    for (Index a = -side; a <= side; ++a)
        for (Index b = -side; b <= side; ++b) {
            const Vec2 p((static_cast<Real>(a) + 0.5) * d, (static_cast<Real>(b) + 0.5) * d);
            pts.emplace_back(p.squaredNorm(), p);
        }
    std::stable_sort(pts.begin(), pts.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
    pts.resize(static_cast<std::size_t>(n));
    if (index_order == "rows")
        std::sort(pts.begin(), pts.end(), [](const auto& l, const auto& r) {
            return l.second[1] < r.second[1] || (l.second[1] == r.second[1] && l.second[0] < r.second[0]);
        });
    RowMatrixX2 x(n, 2);
    for (Index i = 0; i < n; ++i) x.row(i) = pts[static_cast<std::size_t>(i)].second.transpose();
    return Drop(x, RowMatrixX2::Zero(n, 2), VectorX::Constant(n, 0.2), VectorX::Ones(n), VectorX::Constant(n, density));
}

double best_of(int reps, const std::function<void()>& f)
{
    double best = 1e300;
    for (int r = 0; r < reps; ++r) {
        const double t0 = omp_get_wtime();
        f();
        best = std::min(best, omp_get_wtime() - t0);
    }
    return best;
}

std::map<std::string, double> sample(const Integrator& integ, const Drop& d, Real interior_radius)
{
    const Index n = d.size();
    const VectorX& m = d.mass();
    const Vec2 c = d.centre_of_mass();
    Real mt = m.sum(), Ixx = 0, Iyy = 0, Ixy = 0, px = 0, py = 0, L = 0, T = 0, rho_in = 0;
    Index n_in = 0;
    for (Index i = 0; i < n; ++i) {
        const Real dx = d.positions()(i, 0) - c[0], dy = d.positions()(i, 1) - c[1];
        Ixx += m[i] * dx * dx;
        Iyy += m[i] * dy * dy;
        Ixy += m[i] * dx * dy;
        px += m[i] * d.velocities()(i, 0);
        py += m[i] * d.velocities()(i, 1);
        L += m[i] * (dx * d.velocities()(i, 1) - dy * d.velocities()(i, 0));
        T += m[i] * d.temperature()[i];
        if (dx * dx + dy * dy < interior_radius * interior_radius) {
            rho_in += d.density()[i];
            ++n_in;
        }
    }
    const Real mean = 0.5 * (Ixx + Iyy), gap = std::sqrt(0.25 * (Ixx - Iyy) * (Ixx - Iyy) + Ixy * Ixy);
    const Energy e = integ.energy();
    return {{"time", integ.time()}, {"step", double(integ.step_count())},
            {"aspect_ratio_fixed", std::sqrt(Iyy / Ixx)}, {"aspect_ratio_principal", std::sqrt((mean + gap) / (mean - gap))},
            {"com_x", c[0]}, {"com_y", c[1]}, {"kinetic", e.kinetic}, {"thermal", e.thermal},
            {"cohesive", e.cohesive}, {"total_energy", e.total}, {"temperature", T / mt},
            {"interior_density", n_in ? rho_in / double(n_in) : std::nan("")},
            {"momentum_x", px}, {"momentum_y", py}, {"angular_momentum", L}};
}

//! The C++-only run: shear the disc, integrate, write the run file.
void write_run(const Options& o, Drop drop, Real density)
{
    Parameters p;
    p.kernel = o.kernel;
    const Index n = drop.size();
    const Real R = std::sqrt(drop.mass().sum() / (3.14159265358979323846 * density));
    const BuildInfo b = build_info();
    char json[2048];
    std::snprintf(json, sizeof json,
                  "{\"model\": {\"kernel\": \"%s\", \"h\": %.17g, \"H\": %.17g, \"alpha\": %.17g, \"beta\": %.17g, "
                  "\"k\": %.17g, \"xi\": %.17g, \"kappa\": %.17g, \"eta\": %.17g, \"zeta\": %.17g, \"kgc\": %s, "
                  "\"density\": \"%s\", \"work\": \"%s\", \"shepard_every\": %d, \"delta\": %.17g, "
                  "\"interface_relaxation\": %.17g, \"interface_acceleration\": %.17g, \"relaxation_cap\": %s, \"dt\": %.17g}, "
                  "\"drop\": {\"particles\": %lld}, "
                  "\"experiment\": {\"aspect_ratio\": %.17g, \"t_end\": %.17g, \"sample_every\": %lld}}",
                  p.kernel.c_str(), p.h, p.H, p.alpha, p.beta, p.k, p.xi, p.kappa, p.eta, p.zeta, p.kgc ? "true" : "false",
                  p.density.c_str(), p.work.c_str(), p.shepard_every, p.delta, p.interface_relaxation,
                  p.interface_acceleration, p.relaxation_cap ? "true" : "false", p.dt,
                  (long long)n, o.aspect_ratio, double(o.steps) * p.dt, (long long)o.sample_every);
    char toml[2048];
    std::snprintf(toml, sizeof toml,
                  "[model]\nkernel = \"%s\"\nh = %.17g\nH = %.17g\neta = %.17g\ndt = %.17g\n\n"
                  "[experiment]\naspect_ratio = %.17g\nt_end = %.17g\n",
                  p.kernel.c_str(), p.h, p.H, p.eta, p.dt, o.aspect_ratio, double(o.steps) * p.dt);
    H5Writer w(o.output, {{"vdwdrop_version", b.version}, {"compiler", b.compiler}, {"flags", b.flags}, {"pair_lanes", b.pair_lanes},
                          {"git_commit", ""}, {"config_json", json}, {"config_toml", toml}},
               get_num_threads(), n);
    w.write_equilibrium(drop, {{"time", 0.0}, {"interior_density", density}, {"radius", R}});
    drop.deform(o.aspect_ratio);
    Integrator integ(drop, p);
    w.append_sample(sample(integ, drop, 0.5 * R));
    w.append_frame(integ.time(), drop);
    std::string status = "completed";
    try {
        while (integ.step_count() < o.steps) {
            const Index chunk = std::min(o.sample_every - integ.step_count() % o.sample_every, o.steps - integ.step_count());
            integ.run(chunk);
            w.append_sample(sample(integ, drop, 0.5 * R));
            if (integ.step_count() % o.frame_every == 0 || integ.step_count() == o.steps) w.append_frame(integ.time(), drop);
        }
    } catch (const NumericalError& e) {
        status = std::string("failed: ") + e.what();
        w.close(status);
        throw;
    }
    w.close(status);
}

} // namespace

int main(int argc, char** argv)
{
    const Options o = parse(argc, argv);
    try {
        if (o.threads > 0) set_num_threads(o.threads);
        const Parameters p;
        const Kernel ks(o.kernel, p.h), kl(o.kernel, p.H);
        Drop drop = lattice_disc(o.particles, 1.894427, o.index_order);
        const RowMatrixX2& x = drop.positions();
        const Index n = drop.size();
        CellList cells(ks.support(), kl.support());

        // Neighbour build: cell list plus one counting traversal per radius.
        Index short_pairs = 0, long_pairs = 0;
        const double t_build = best_of(o.repetitions, [&] {
            cells.build(x);
            Index s = 0, l = 0;
#pragma omp parallel for schedule(static) reduction(+ : s, l)
            for (Index i = 0; i < n; ++i) {
                cells.for_each_neighbour(x, i, kl.support(), [&](Index, Real, Real, Real r2) {
                    ++l;
                    if (r2 < ks.support() * ks.support()) ++s;
                });
            }
            short_pairs = s;
            long_pairs = l;
        });

        // Density summation over each radius (rho_i = m W(0) + sum_j m_j W_ij).
        VectorX rho(n);
        auto summation = [&](const Kernel& k) {
            return best_of(o.repetitions, [&] {
#pragma omp parallel for schedule(static)
                for (Index i = 0; i < n; ++i) {
                    Real s = k.w(0);
                    cells.for_each_neighbour(x, i, k.support(), [&](Index, Real, Real, Real r2) { s += k.w(std::sqrt(r2)); });
                    rho[i] = s;
                }
            });
        };
        const double t_sum_short = summation(ks);
        const double t_sum_long = summation(kl);

        // Bare sweep: distances and kernel derivatives only, summed (the floor of any implementation).
        Real sink = 0;
        auto bare = [&](const Kernel& k) {
            return best_of(o.repetitions, [&] {
                Real total = 0;
#pragma omp parallel for schedule(static) reduction(+ : total)
                for (Index i = 0; i < n; ++i) {
                    Real s = 0;
                    cells.for_each_neighbour(x, i, k.support(), [&](Index, Real, Real, Real r2) { s += k.dwdr(std::sqrt(r2)); });
                    total += s;
                }
                sink += total;
            });
        };
        const double t_bare_short = bare(ks);
        const double t_bare_long = bare(kl);

        // Divider floor: r = sqrt(r^2) and 1/r for every pair within 2H and every pair within 2h, as
        // the scheme's gradients x_ij/r dW/dr need them for each ordered pair the lists sum over.
        // Both are correctly rounded: another way to them changes results.
        std::vector<Real> pair_r2;
        pair_r2.reserve(static_cast<std::size_t>(short_pairs + long_pairs));
        for (Index i = 0; i < n; ++i)
            cells.for_each_neighbour(x, i, kl.support(), [&](Index, Real, Real, Real r2) {
                pair_r2.push_back(r2);
                if (r2 < ks.support() * ks.support()) pair_r2.push_back(r2);
            });
        const double t_divider = best_of(o.repetitions, [&] {
            const Real* v = pair_r2.data();
            const Index m = static_cast<Index>(pair_r2.size());
            Real total = 0;
#pragma omp parallel for simd schedule(static) reduction(+ : total)
            for (Index q = 0; q < m; ++q) {
                const Real r = std::sqrt(v[q]);
                total += r + (r > 0 ? 1 / r : Real(0));
            }
            sink += total;
        });

        // Full integrator steps of the standard case.
        Parameters sp;
        sp.kernel = o.kernel;
        sp.skin = o.skin;
        sp.cohesive_every = o.cohesive_every;
        sp.short_skin = o.short_skin;
        if (o.scheme == "plain") {
            sp.kgc = false;
            sp.interface_relaxation = 0;
        }
        Integrator integ(drop, sp);
        integ.run(1); // first evaluation and allocations outside the timing
        integ.reset_phase_times();
        const double t0 = omp_get_wtime();
        integ.run(o.steps);
        const double t_steps = omp_get_wtime() - t0;
        const PhaseTimes& ph = integ.phase_times();
        const double per_step = o.steps > 0 ? t_steps / double(o.steps) : 0;
        // The floor over the integrator's own Verlet lists (what a step must at least sweep).
        const double floor_step = best_of(o.repetitions, [&] { sink += integ.bare_sweep(); });
        // An energy sample (its cohesive density sum over the long list), and a rebuild of both
        // Verlet lists from the cell list at the current positions (last: it replaces the lists).
        const double t_energy = best_of(o.repetitions, [&] { sink += integ.energy().total; });
        const double t_lists = best_of(o.repetitions, [&] { integ.set_verlet_reference(RowMatrixX2(integ.drop().positions())); });
        const BuildInfo b = build_info();

        std::printf("{\"particles\": %lld, \"threads\": %d, \"cohesive_every\": %d, \"repetitions\": %d, \"steps\": %lld, \"kernel\": \"%s\", \"index_order\": \"%s\", \"scheme\": \"%s\", "
                    "\"short_pairs\": %lld, \"long_pairs\": %lld, "
                    "\"seconds_neighbour_build\": %.6g, \"seconds_density_short\": %.6g, \"seconds_density_long\": %.6g, "
                    "\"pairs_per_second_density_short\": %.6g, \"pairs_per_second_density_long\": %.6g, "
                    "\"seconds_bare_short\": %.6g, \"seconds_bare_long\": %.6g, \"seconds_bare_verlet\": %.6g, "
                    "\"seconds_steps\": %.6g, \"seconds_per_step\": %.6g, \"particle_steps_per_second\": %.6g, "
                    "\"pairs_per_second_short\": %.6g, \"pairs_per_second_long\": %.6g, "
                    "\"step_over_bare_floor\": %.4g, \"seconds_divider_floor\": %.6g, \"step_over_divider_floor\": %.4g, "
                    "\"seconds_energy\": %.6g, \"seconds_verlet_build\": %.6g, "
                    "\"phase_share\": {\"neighbours\": %.4f, \"pairs_and_cohesive\": %.4f, \"density\": %.4f, \"force\": %.4f, \"integration\": %.4f}, \"list_rebuilds\": %lld, \"short_list_rebuilds\": %lld, "
                    "\"version\": \"%s\", \"compiler\": \"%s\", \"flags\": \"%s\", \"pair_lanes\": \"%s\", \"checksum\": %.6g}\n",
                    (long long)n, get_num_threads(), o.cohesive_every, o.repetitions, (long long)o.steps, o.kernel.c_str(), o.index_order.c_str(), o.scheme.c_str(),
                    (long long)short_pairs, (long long)long_pairs, t_build, t_sum_short, t_sum_long,
                    double(short_pairs) / t_sum_short, double(long_pairs) / t_sum_long, t_bare_short, t_bare_long, floor_step,
                    t_steps, per_step, per_step > 0 ? double(n) / per_step : 0.0,
                    per_step > 0 ? double(integ.short_pairs()) / per_step : 0.0,
                    per_step > 0 ? double(integ.long_pairs()) / (per_step * o.cohesive_every) : 0.0,
                    floor_step > 0 ? per_step / floor_step : 0.0, t_divider, t_divider > 0 ? per_step / t_divider : 0.0,
                    t_energy, t_lists,
                    t_steps > 0 ? ph.neighbours / t_steps : 0.0, t_steps > 0 ? ph.pairs / t_steps : 0.0,
                    t_steps > 0 ? ph.density / t_steps : 0.0, t_steps > 0 ? ph.force / t_steps : 0.0,
                    t_steps > 0 ? ph.integration / t_steps : 0.0, (long long)integ.list_rebuilds(), (long long)integ.short_list_rebuilds(), b.version.c_str(), b.compiler.c_str(),
                    b.flags.c_str(), b.pair_lanes.c_str(), sink + rho.sum());
        if (!o.output.empty()) {
            write_run(o, lattice_disc(o.particles, 1.894427, o.index_order), 1.894427);
            std::fprintf(stderr, "vdwdrop-bench: wrote %s\n", o.output.c_str());
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vdwdrop-bench: %s\n", e.what());
        return 2;
    }
    return 0;
}
