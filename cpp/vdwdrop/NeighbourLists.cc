//! \file NeighbourLists.cc
//! \brief The long (2H) and short (2h) Verlet lists: when to rebuild them and how.
#include "vdwdrop/Integrator.h"

#include <omp.h>

#include <algorithm>
#include <cstring>

namespace vdwdrop {

namespace {
// Has some particle moved more than skin/2 from its reference position?
bool moved_beyond_half(const RowMatrixX2& x, const RowMatrixX2& reference, Real skin)
{
    const Real limit = 0.25 * skin * skin;
    for (Index i = 0; i < x.rows(); ++i)
        if ((x.row(i) - reference.row(i)).squaredNorm() > limit) return true;
    return false;
}

// Appends the distinct indices of `row` to `out` in increasing order (the canonical order of a
// Verlet row: sums do not depend on the cell layout). Where the row's index range spans no more
// 64-bit words than it has entries, it marks them in `bits` (all zero, and left so) and scans the
// words, which is cheaper than sorting; otherwise it sorts.
void append_in_index_order(std::vector<std::int32_t>& row, std::vector<std::uint64_t>& bits, std::vector<std::int32_t>& out)
{
    if (row.empty()) return;
    const auto [lo, hi] = std::minmax_element(row.begin(), row.end());
    const std::size_t first = static_cast<std::size_t>(*lo) / 64, last = static_cast<std::size_t>(*hi) / 64;
    if (last - first + 1 > row.size()) {
        std::sort(row.begin(), row.end());
        out.insert(out.end(), row.begin(), row.end());
        return;
    }
    for (const std::int32_t j : row) bits[static_cast<std::size_t>(j) / 64] |= std::uint64_t(1) << (j % 64);
    for (std::size_t w = first; w <= last; ++w) {
        std::uint64_t word = bits[w];
        bits[w] = 0;
        while (word != 0) {
            out.push_back(static_cast<std::int32_t>(64 * w + static_cast<std::size_t>(__builtin_ctzll(word))));
            word &= word - 1;
        }
    }
}
} // namespace

void Integrator::update_verlet_list()
{
    const RowMatrixX2& x = m_drop.positions();
    if (!lists_cover(x)) {
        build_verlet_lists(RowMatrixX2(x));
        return;
    }
    // The short list holds every pair closer than 2h until some particle has moved more than
    // short_skin/2 from where it was built (and the long list, still valid, holds every pair
    // closer than 2h + short_skin <= 2H at those positions).
    if (moved_beyond_half(x, m_short_x, m_p.short_list_skin())) build_short_list(x);
}

bool Integrator::lists_cover(const RowMatrixX2& x) const
{
    // Until some particle has moved more than skin/2 from where the lists were built, every pair
    // closer than 2H (2h) is in the long (short) list.
    return m_long_valid && !moved_beyond_half(x, m_long_x, m_p.skin);
}

RowMatrixX2 Integrator::verlet_reference() const { return m_long_valid ? m_long_x : RowMatrixX2(0, 2); }

void Integrator::set_verlet_reference(const RowMatrixX2& reference)
{
    if (reference.rows() == 0) {
        m_long_valid = false;
        return;
    }
    if (reference.rows() != m_drop.size())
        throw std::invalid_argument("verlet reference: positions must have one row per particle");
    build_verlet_lists(reference);
}

void Integrator::build_verlet_lists(RowMatrixX2 reference)
{
    // The lists are a function of the reference positions alone, so restoring the reference
    // (checkpoints) restores the lists exactly.
    const RowMatrixX2& x = reference;
    const Index n = m_drop.size();
    const Real radius = 2 * m_p.H + m_p.skin;
    m_cells.build(x);
    m_long_start.assign(static_cast<std::size_t>(n) + 1, 0);
    m_row_buffers.resize(static_cast<std::size_t>(omp_get_max_threads()));
#pragma omp parallel
    {
        // One cell search per row into this thread's buffer (its rows are a contiguous range of
        // i), then one copy into place once the row offsets are known.
        const Index t = omp_get_thread_num(), threads = omp_get_num_threads();
        const Index begin = n * t / threads, end = n * (t + 1) / threads;
        std::vector<std::int32_t>& buffer = m_row_buffers[static_cast<std::size_t>(t)];
        buffer.clear();
        std::vector<std::int32_t> row;
        std::vector<std::uint64_t> bits(static_cast<std::size_t>((n + 63) / 64), 0);
        for (Index i = begin; i < end; ++i) {
            row.clear();
            m_cells.append_neighbours(i, radius, row);
            append_in_index_order(row, bits, buffer);
            m_long_start[static_cast<std::size_t>(i) + 1] = static_cast<Index>(row.size());
        }
#pragma omp barrier
#pragma omp single
        {
            for (Index i = 0; i < n; ++i) m_long_start[static_cast<std::size_t>(i) + 1] += m_long_start[static_cast<std::size_t>(i)];
            m_long_j.resize(static_cast<std::size_t>(m_long_start.back()));
        }
        std::copy(buffer.begin(), buffer.end(), m_long_j.begin() + static_cast<std::ptrdiff_t>(m_long_start[static_cast<std::size_t>(begin)]));
    }
    m_long_x = std::move(reference);
    m_long_valid = true;
    ++m_rebuilds;
    build_short_list(m_long_x);
}

void Integrator::build_short_list(const RowMatrixX2& positions)
{
    // The long list's entries closer than 2h + short_skin, in its (increasing j) order. The test is
    // evaluated once per entry (flags), so that counting and filling cannot disagree.
    const Real* x = positions.data();
    const Index n = m_drop.size();
    const Real rs = 2 * m_p.h + m_p.short_list_skin(), rs2 = rs * rs;
    m_short_keep.resize(m_long_j.size());
    m_short_len.assign(static_cast<std::size_t>(n), 0);
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
        const Real xi = x[2 * i], yi = x[2 * i + 1];
        Index c = 0;
        for (Index p = m_long_start[static_cast<std::size_t>(i)]; p < m_long_start[static_cast<std::size_t>(i) + 1]; ++p) {
            const std::int32_t j = m_long_j[static_cast<std::size_t>(p)];
            const Real dx = xi - x[2 * j], dy = yi - x[2 * j + 1];
            const bool keep = dx * dx + dy * dy < rs2;
            m_short_keep[static_cast<std::size_t>(p)] = keep;
            c += keep;
        }
        m_short_len[static_cast<std::size_t>(i)] = c;
    }
    const Index chunks = (n + kLanes - 1) / kLanes;
    m_short_chunk.assign(static_cast<std::size_t>(chunks) + 1, 0);
    for (Index c = 0; c < chunks; ++c) {
        const auto first = m_short_len.begin() + c * kLanes;
        const Index longest = *std::max_element(first, first + std::min(kLanes, n - c * kLanes));
        m_short_chunk[static_cast<std::size_t>(c) + 1] = m_short_chunk[static_cast<std::size_t>(c)] + longest * kLanes;
    }
    const std::size_t total = static_cast<std::size_t>(m_short_chunk.back());
    m_short_j.resize(total);
#pragma omp parallel
    {
        std::vector<std::int32_t> kept;
#pragma omp for schedule(static)
        for (Index c = 0; c < chunks; ++c) {
            const Index slots = chunk_slots(c);
            for (Index k = 0; k < kLanes; ++k) {
                // The row's kept entries, gathered without a branch per entry (the test is a
                // coin flip for a third of them), then its padding (j = i, or 0 in the lanes past
                // the last particle).
                const Index i = c * kLanes + k;
                std::size_t q = chunk_base(c) + static_cast<std::size_t>(k);
                Index len = 0;
                if (i < n) {
                    const Index lb = m_long_start[static_cast<std::size_t>(i)], le = m_long_start[static_cast<std::size_t>(i) + 1];
                    kept.resize(static_cast<std::size_t>(le - lb) + 1);
                    for (Index p = lb; p < le; ++p) {
                        kept[static_cast<std::size_t>(len)] = m_long_j[static_cast<std::size_t>(p)];
                        len += m_short_keep[static_cast<std::size_t>(p)];
                    }
                    for (Index e = 0; e < len; ++e, q += kLanes) m_short_j[q] = kept[static_cast<std::size_t>(e)];
                }
                for (Index e = len; e < slots; ++e, q += kLanes) m_short_j[q] = static_cast<std::int32_t>(lane_particle(c, k));
            }
        }
    }
    m_short_dx.resize(total);
    m_short_dy.resize(total);
    m_short_w.resize(total);
    m_short_gx.resize(total);
    m_short_gy.resize(total);
    m_short_heat.resize(total);
    m_short_x = positions;
    ++m_short_rebuilds;
}


} // namespace vdwdrop
