//! \file CellList.cc
#include "vdwdrop/CellList.h"

#include <algorithm>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace vdwdrop {

namespace {
struct CellKey {
    std::int64_t cy, cx;
    bool operator<(const CellKey& o) const noexcept { return cy < o.cy || (cy == o.cy && cx < o.cx); }
    bool operator==(const CellKey& o) const noexcept { return cy == o.cy && cx == o.cx; }
};

// Coordinates beyond this many cells from the origin would overflow the integer cell keys.
constexpr Real max_cell_coordinate = 1e15;
} // namespace

CellList::CellList(Real cell_size, Real max_radius) : m_cell_size(cell_size), m_max_radius(max_radius)
{
    if (!(cell_size > 0) || !std::isfinite(cell_size))
        throw std::invalid_argument("cell list: cell_size must be a finite number > 0");
    if (!(max_radius > 0) || !std::isfinite(max_radius))
        throw std::invalid_argument("cell list: search radius must be a finite number > 0");
    m_max_rings = rings_for(max_radius);
}

void CellList::build(const RowMatrixX2& x)
{
    const Index n = x.rows();
    std::vector<CellKey> key(static_cast<std::size_t>(n));
    const Real inv = 1.0 / m_cell_size;
    for (Index i = 0; i < n; ++i) {
        const Real fx = std::floor(x(i, 0) * inv), fy = std::floor(x(i, 1) * inv);
        if (!std::isfinite(fx) || !std::isfinite(fy) || std::abs(fx) > max_cell_coordinate
            || std::abs(fy) > max_cell_coordinate) {
            std::ostringstream msg;
            msg << "positions: particle " << i << " has a non-finite or out-of-range position ("
                << x(i, 0) << ", " << x(i, 1) << ")";
            throw std::invalid_argument(msg.str());
        }
        key[static_cast<std::size_t>(i)] = {static_cast<std::int64_t>(fy), static_cast<std::int64_t>(fx)};
    }
    m_sorted.resize(static_cast<std::size_t>(n));
    std::iota(m_sorted.begin(), m_sorted.end(), Index(0));
    std::sort(m_sorted.begin(), m_sorted.end(), [&](Index a, Index b) {
        const auto& ka = key[static_cast<std::size_t>(a)];
        const auto& kb = key[static_cast<std::size_t>(b)];
        return ka < kb || (ka == kb && a < b);
    });

    std::vector<CellKey> cells;
    m_cell_start.clear();
    m_cell_of.assign(static_cast<std::size_t>(n), 0);
    for (Index p = 0; p < n; ++p) {
        const Index i = m_sorted[static_cast<std::size_t>(p)];
        const CellKey& k = key[static_cast<std::size_t>(i)];
        if (cells.empty() || !(cells.back() == k)) {
            cells.push_back(k);
            m_cell_start.push_back(p);
        }
        m_cell_of[static_cast<std::size_t>(i)] = static_cast<Index>(cells.size()) - 1;
    }
    m_cell_start.push_back(n);
    m_sorted_j.resize(static_cast<std::size_t>(n));
    m_sorted_x.resize(static_cast<std::size_t>(n));
    m_sorted_y.resize(static_cast<std::size_t>(n));
    m_slot_of.resize(static_cast<std::size_t>(n));
    for (Index p = 0; p < n; ++p) {
        const Index i = m_sorted[static_cast<std::size_t>(p)];
        m_slot_of[static_cast<std::size_t>(i)] = static_cast<std::size_t>(p);
        m_sorted_j[static_cast<std::size_t>(p)] = static_cast<std::int32_t>(i);
        m_sorted_x[static_cast<std::size_t>(p)] = x(i, 0);
        m_sorted_y[static_cast<std::size_t>(p)] = x(i, 1);
    }

    // Adjacency of occupied cells within m_max_rings, found by binary search in the sorted keys.
    const Index ncell = static_cast<Index>(cells.size());
    m_adj_start.assign(static_cast<std::size_t>(ncell) + 1, 0);
    m_adj.clear();
    for (Index c = 0; c < ncell; ++c) {
        m_adj_start[static_cast<std::size_t>(c)] = static_cast<Index>(m_adj.size());
        const CellKey& k = cells[static_cast<std::size_t>(c)];
        for (int dy = -m_max_rings; dy <= m_max_rings; ++dy) {
            for (int dx = -m_max_rings; dx <= m_max_rings; ++dx) {
                const CellKey q{k.cy + dy, k.cx + dx};
                auto it = std::lower_bound(cells.begin(), cells.end(), q);
                if (it != cells.end() && *it == q)
                    m_adj.emplace_back(static_cast<Index>(it - cells.begin()),
                                       std::max(std::abs(dx), std::abs(dy)));
            }
        }
    }
    m_adj_start[static_cast<std::size_t>(ncell)] = static_cast<Index>(m_adj.size());
}

void CellList::append_neighbours(Index i, Real radius, std::vector<std::int32_t>& out) const
{
    const Index c = m_cell_of[static_cast<std::size_t>(i)];
    const std::size_t slot = m_slot_of[static_cast<std::size_t>(i)];
    const Real xi = m_sorted_x[slot], yi = m_sorted_y[slot];
    const Real r2max = radius * radius;
    const int rings = rings_for(radius);
    const Index begin = m_adj_start[static_cast<std::size_t>(c)];
    const Index end = m_adj_start[static_cast<std::size_t>(c) + 1];
    for (Index a = begin; a < end; ++a) {
        const auto& adj = m_adj[static_cast<std::size_t>(a)];
        if (adj.second > rings) continue;
        const std::size_t pbegin = static_cast<std::size_t>(m_cell_start[static_cast<std::size_t>(adj.first)]);
        const std::size_t pend = static_cast<std::size_t>(m_cell_start[static_cast<std::size_t>(adj.first) + 1]);
        std::size_t len = out.size();
        out.resize(len + (pend - pbegin));
        std::int32_t* o = out.data();
        const auto ii = static_cast<std::int32_t>(i);
        for (std::size_t p = pbegin; p < pend; ++p) {
            // Written unconditionally, kept by advancing: the in-range test is a coin flip for a
            // third of the candidates, too often for a branch.
            const Real dx = xi - m_sorted_x[p], dy = yi - m_sorted_y[p];
            const std::int32_t j = m_sorted_j[p];
            o[len] = j;
            len += static_cast<std::size_t>((dx * dx + dy * dy < r2max) & (j != ii));
        }
        out.resize(len);
    }
}

std::vector<std::pair<Index, Index>> neighbour_pairs(const RowMatrixX2& x, Real radius)
{
    if (!(radius > 0) || !std::isfinite(radius)) {
        std::ostringstream msg;
        msg << "radius must be a finite number > 0, got " << radius;
        throw std::invalid_argument(msg.str());
    }
    std::vector<std::pair<Index, Index>> pairs;
    if (x.rows() == 0) return pairs;
    CellList cells(radius, radius);
    cells.build(x);
    for (Index i = 0; i < x.rows(); ++i) {
        const std::size_t first = pairs.size();
        cells.for_each_neighbour(x, i, radius, [&](Index j, Real, Real, Real) {
            if (j > i) pairs.emplace_back(i, j);
        });
        std::sort(pairs.begin() + static_cast<std::ptrdiff_t>(first), pairs.end());
    }
    return pairs;
}

} // namespace vdwdrop
