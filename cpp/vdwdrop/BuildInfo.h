//! \file BuildInfo.h
//! \brief What built this library: version, compiler and flags, recorded in every output file.
#pragma once

#include <string>

namespace vdwdrop {
struct BuildInfo {
    std::string version, compiler, flags;
    std::string pair_lanes; //!< "AVX-512", "AVX2" or "portable": the pair pass's arithmetic (PairLanes.h)
};
BuildInfo build_info();
} // namespace vdwdrop
