//! \file BuildInfo.cc
#include "vdwdrop/BuildInfo.h"

namespace vdwdrop {
BuildInfo build_info() { return {VDWDROP_VERSION, VDWDROP_COMPILER, VDWDROP_FLAGS}; }
} // namespace vdwdrop
