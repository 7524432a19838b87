//! \file export_Neighbours.cc
//! \brief neighbour_pairs and thread control.
#include "exports.h"

#include "vdwdrop/CellList.h"
#include "vdwdrop/Threads.h"
#include "arrays.h"

#include <pybind11/numpy.h>

namespace py = pybind11;
using namespace pybind11::literals;

namespace vdwdrop::detail {

void export_Neighbours(py::module_& m)
{
    m.def(
        "neighbour_pairs",
        [](py::object positions, Real radius) {
            const RowMatrixX2 x = to_rows2(positions, "positions", -1);
            std::vector<std::pair<Index, Index>> pairs;
            {
                py::gil_scoped_release release;
                pairs = neighbour_pairs(x, radius);
            }
            py::array_t<std::int64_t> out({static_cast<py::ssize_t>(pairs.size()), py::ssize_t(2)});
            auto v = out.mutable_unchecked<2>();
            for (std::size_t p = 0; p < pairs.size(); ++p) {
                v(static_cast<py::ssize_t>(p), 0) = pairs[p].first;
                v(static_cast<py::ssize_t>(p), 1) = pairs[p].second;
            }
            return out;
        },
        "positions"_a, "radius"_a, R"pbdoc(
All pairs i < j with |x_i − x_j| < radius, from the cell-linked list.

Parameters
----------
positions : (N, 2) array_like of float
radius : float (> 0)

Returns
-------
(M, 2) numpy.ndarray of int64, sorted by (i, j).
)pbdoc");
    m.def("set_num_threads", &set_num_threads, "n"_a, "Number of OpenMP threads for the pair loops (>= 1).");
    m.def("get_num_threads", &get_num_threads, "Number of OpenMP threads the pair loops use.");
}

} // namespace vdwdrop::detail
