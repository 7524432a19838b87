//! \file BuildInfo.h
//! \brief What built this library: version, compiler and flags, recorded in every output file.
#pragma once

#include <string>

namespace vdwdrop {
struct BuildInfo {
    std::string version, compiler, flags;
};
BuildInfo build_info();
} // namespace vdwdrop
