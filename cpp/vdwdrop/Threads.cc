//! \file Threads.cc
#include "vdwdrop/Threads.h"

#include <omp.h>

#include <stdexcept>
#include <string>

namespace vdwdrop {
void set_num_threads(int n)
{
    if (n < 1) throw std::invalid_argument("num_threads must be >= 1, got " + std::to_string(n));
    omp_set_num_threads(n);
}
int get_num_threads() { return omp_get_max_threads(); }
} // namespace vdwdrop
