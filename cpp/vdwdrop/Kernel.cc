//! \file Kernel.cc
#include "vdwdrop/Kernel.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vdwdrop {

namespace {
constexpr Real pi = 3.14159265358979323846;

Real normalisation_of(KernelType type, Real h)
{
    switch (type) {
    case KernelType::Hyperbolic: return 1.0 / (3.0 * pi * h * h);
    case KernelType::CubicSpline: return 10.0 / (7.0 * pi * h * h);
    case KernelType::WendlandC2: return 7.0 / (4.0 * pi * h * h);
    }
    return 0;
}
} // namespace

Kernel::Kernel(KernelType type, Real h) : m_type(type), m_h(h)
{
    if (!(h > 0) || !std::isfinite(h)) {
        std::ostringstream msg;
        msg << "kernel smoothing length h must be a finite number > 0, got " << h;
        throw std::invalid_argument(msg.str());
    }
    m_inv_h = 1.0 / h;
    m_alpha = normalisation_of(type, h);
}

Kernel::Kernel(const std::string& name, Real h) : Kernel(parse(name), h) { }

std::string Kernel::name() const
{
    switch (m_type) {
    case KernelType::Hyperbolic: return "hyperbolic";
    case KernelType::CubicSpline: return "cubic";
    case KernelType::WendlandC2: return "wendland_c2";
    }
    return "?";
}

std::vector<std::string> Kernel::names() { return {"hyperbolic", "cubic", "wendland_c2"}; }

KernelType Kernel::parse(const std::string& name)
{
    if (name == "hyperbolic") return KernelType::Hyperbolic;
    if (name == "cubic" || name == "cubic_spline") return KernelType::CubicSpline;
    if (name == "wendland_c2" || name == "wendland") return KernelType::WendlandC2;
    throw std::invalid_argument("unknown kernel '" + name
                                + "'; allowed: 'hyperbolic', 'cubic' (or 'cubic_spline'), "
                                  "'wendland_c2' (or 'wendland')");
}

} // namespace vdwdrop
