//! Cell-list neighbour pairs against brute force.
#include "check.h"
#include "vdwdrop/CellList.h"

#include <algorithm>
#include <limits>
#include <random>
#include <stdexcept>

using namespace vdwdrop;

namespace {
std::vector<std::pair<Index, Index>> brute(const RowMatrixX2& x, double radius)
{
    std::vector<std::pair<Index, Index>> out;
    for (Index i = 0; i < x.rows(); ++i)
        for (Index j = i + 1; j < x.rows(); ++j) {
            const double dx = x(i, 0) - x(j, 0), dy = x(i, 1) - x(j, 1);
            if (dx * dx + dy * dy < radius * radius) out.emplace_back(i, j);
        }
    return out;
}
} // namespace

TEST_CASE(random_points_match_brute_force)
{
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> U(-10, 10);
    for (double radius : {0.7, 2.7, 5.4}) {
        RowMatrixX2 x(600, 2);
        for (Index i = 0; i < x.rows(); ++i) x.row(i) << U(rng), U(rng);
        CHECK(neighbour_pairs(x, radius) == brute(x, radius));
    }
}

TEST_CASE(lattice_pairs_exactly_at_radius_are_excluded)
{
    RowMatrixX2 x(100, 2);
    for (Index i = 0; i < 100; ++i) x.row(i) << double(i % 10), double(i / 10);
    const auto p = neighbour_pairs(x, 1.0); // spacing == radius: strict inequality leaves none
    CHECK(p.empty());
    CHECK(neighbour_pairs(x, 1.0000001) == brute(x, 1.0000001));
    CHECK(neighbour_pairs(x, 1.0000001).size() == 180u);
}

TEST_CASE(far_apart_points_and_small_sets)
{
    RowMatrixX2 x(4, 2);
    x << 0, 0, 0.5, 0, 1e6, 1e6, 1e6 + 0.5, 1e6;
    const auto p = neighbour_pairs(x, 1.0);
    CHECK(p.size() == 2u);
    CHECK(p == brute(x, 1.0));
    CHECK(neighbour_pairs(RowMatrixX2(0, 2), 1.0).empty());
    CHECK(neighbour_pairs(RowMatrixX2::Zero(1, 2), 1.0).empty());
}

TEST_CASE(nan_positions_and_bad_radius_throw)
{
    RowMatrixX2 x = RowMatrixX2::Zero(3, 2);
    x(1, 0) = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS(neighbour_pairs(x, 1.0), std::invalid_argument);
    CHECK_THROWS(neighbour_pairs(RowMatrixX2::Zero(3, 2), 0.0), std::invalid_argument);
}

TEST_CASE(two_radii_from_one_structure)
{
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(-8, 8);
    RowMatrixX2 x(400, 2);
    for (Index i = 0; i < x.rows(); ++i) x.row(i) << U(rng), U(rng);
    CellList cells(2.7, 5.4);
    cells.build(x);
    for (double radius : {2.7, 5.4}) {
        std::vector<std::pair<Index, Index>> got;
        for (Index i = 0; i < x.rows(); ++i)
            cells.for_each_neighbour(x, i, radius, [&](Index j, double, double, double) {
                if (j > i) got.emplace_back(i, j);
            });
        std::sort(got.begin(), got.end());
        CHECK(got == brute(x, radius));
    }
}

TEST_MAIN()
