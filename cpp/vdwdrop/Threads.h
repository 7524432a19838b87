//! \file Threads.h
//! \brief OpenMP thread control for the pair loops.
#pragma once

namespace vdwdrop {
//! Number of threads the pair loops use (n >= 1); throws std::invalid_argument otherwise.
void set_num_threads(int n);
int get_num_threads();
} // namespace vdwdrop
