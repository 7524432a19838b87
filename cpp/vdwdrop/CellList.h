//! \file CellList.h
//! \brief Sparse cell-linked list serving several search radii from one structure.
#pragma once

#include "vdwdrop/Types.h"

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace vdwdrop {

//! A cell-linked list over occupied cells only (sorted cell keys, no dense box), so memory stays
//! O(N) however far a few particles fly. Cells have side `cell_size`; a query of radius R visits
//! the ceil(R / cell_size) rings of cells around a particle's own cell.
/*! Neighbour order is fixed by the positions alone: cells in (dy, dx) order, particles within a
    cell in increasing index. Any sum over a particle's neighbours is therefore the same for any
    thread count.
*/
class CellList {
public:
    //! \param cell_size side of a cell (> 0)  \param max_radius largest radius a query will use
    CellList(Real cell_size, Real max_radius);

    //! Sort the particles into cells. Throws std::invalid_argument on a non-finite position.
    void build(const RowMatrixX2& x);

    Real cell_size() const noexcept { return m_cell_size; }
    Real max_radius() const noexcept { return m_max_radius; }
    Index num_particles() const noexcept { return static_cast<Index>(m_cell_of.size()); }
    Index num_cells() const noexcept { return static_cast<Index>(m_cell_start.size()) - 1; }

    //! Call f(j, dx, dy, r2) for every j != i with r2 = |x_i - x_j|^2 < radius^2, where
    //! (dx, dy) = x_i - x_j, in the fixed neighbour order. radius must be <= max_radius.
    template <class F> void for_each_neighbour(const RowMatrixX2& x, Index i, Real radius, F&& f) const
    {
        const Real xi = x(i, 0), yi = x(i, 1);
        const Real r2max = radius * radius;
        const int rings = rings_for(radius);
        const Index c = m_cell_of[static_cast<std::size_t>(i)];
        const Index begin = m_adj_start[static_cast<std::size_t>(c)];
        const Index end = m_adj_start[static_cast<std::size_t>(c) + 1];
        for (Index a = begin; a < end; ++a) {
            const auto& adj = m_adj[static_cast<std::size_t>(a)];
            if (adj.second > rings) continue;
            const Index cell = adj.first;
            const Index pbegin = m_cell_start[static_cast<std::size_t>(cell)];
            const Index pend = m_cell_start[static_cast<std::size_t>(cell) + 1];
            for (Index p = pbegin; p < pend; ++p) {
                const Index j = m_sorted[static_cast<std::size_t>(p)];
                const Real dx = xi - x(j, 0);
                const Real dy = yi - x(j, 1);
                const Real r2 = dx * dx + dy * dy;
                if (r2 < r2max && j != i) f(j, dx, dy, r2);
            }
        }
    }

    //! Append to `out` every j != i with |x_i - x_j|^2 < radius^2 at the positions of the last
    //! build, in the fixed neighbour order (the j for_each_neighbour visits with those positions),
    //! without a branch per candidate. radius must be <= max_radius.
    void append_neighbours(Index i, Real radius, std::vector<std::int32_t>& out) const;

private:
    int rings_for(Real radius) const noexcept
    {
        return static_cast<int>(std::ceil(radius / m_cell_size - 1e-12));
    }

    Real m_cell_size;
    Real m_max_radius;
    int m_max_rings;
    std::vector<Index> m_sorted;                //!< particle indices ordered by cell, then index
    std::vector<std::int32_t> m_sorted_j;       //!< the same, as the Verlet lists store them
    std::vector<Real> m_sorted_x, m_sorted_y;   //!< their positions at the last build, in that order
    std::vector<std::size_t> m_slot_of;         //!< where each particle is in that order
    std::vector<Index> m_cell_start;            //!< start of each occupied cell in m_sorted (+ end)
    std::vector<Index> m_cell_of;               //!< occupied-cell index of each particle
    std::vector<Index> m_adj_start;             //!< start of each cell's adjacency in m_adj (+ end)
    std::vector<std::pair<Index, int>> m_adj;   //!< (neighbour cell, ring) in (dy, dx) order
};

//! All pairs i < j with |x_i - x_j| < radius, sorted by (i, j). Throws on radius <= 0 or NaN.
std::vector<std::pair<Index, Index>> neighbour_pairs(const RowMatrixX2& x, Real radius);

} // namespace vdwdrop
