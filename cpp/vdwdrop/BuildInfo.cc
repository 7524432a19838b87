//! \file BuildInfo.cc
#include "vdwdrop/BuildInfo.h"
#include "vdwdrop/PairLanes.h"

namespace vdwdrop {
BuildInfo build_info()
{
#ifdef VDWDROP_PAIR_LANES
    const char* pair_lanes = lanes::kInstructionSet;
#else
    const char* pair_lanes = "portable";
#endif
    return {VDWDROP_VERSION, VDWDROP_COMPILER, VDWDROP_FLAGS, pair_lanes};
}
} // namespace vdwdrop
