//! \file H5Writer.h
//! \brief Writes the vdwdrop run-file schema (docs/output.md) with the HDF5 C library, so a run
//! without Python is still a first-class result. Linked into the bench only, never into _core.
#pragma once

#include "vdwdrop/Drop.h"

#include <map>
#include <string>
#include <vector>

namespace vdwdrop {

class H5Writer {
public:
    //! Create (truncate) `path` with the root attributes of schema vdwdrop-run/1.
    H5Writer(const std::string& path, const std::map<std::string, std::string>& string_attrs, int threads,
             Index n_particles);
    ~H5Writer();
    H5Writer(const H5Writer&) = delete;
    H5Writer& operator=(const H5Writer&) = delete;

    void write_equilibrium(const Drop& drop, const std::map<std::string, double>& attrs);
    //! Append one value to each named time series (the names of vdwdrop.io.TIMESERIES).
    void append_sample(const std::map<std::string, double>& values);
    void append_frame(double time, const Drop& drop);
    //! Set the root 'finished' and 'status' attributes and close the file.
    void close(const std::string& status);

private:
    long long m_file = -1;
    Index m_n;
    std::vector<std::string> m_series;
    long long m_frames = 0, m_samples = 0;
};

} // namespace vdwdrop
