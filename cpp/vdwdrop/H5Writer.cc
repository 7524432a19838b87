//! \file H5Writer.cc
#include "vdwdrop/H5Writer.h"

#include <hdf5.h>

#include <ctime>
#include <stdexcept>

namespace vdwdrop {

namespace {
const char* const series_names[] = {
    "time", "step", "aspect_ratio_fixed", "aspect_ratio_principal", "com_x", "com_y",
    "kinetic", "thermal", "cohesive", "total_energy", "temperature", "interior_density",
    "momentum_x", "momentum_y", "angular_momentum"};

void check(herr_t status, const char* what)
{
    if (status < 0) throw std::runtime_error(std::string("HDF5 error: ") + what);
}

void set_string_attr(hid_t obj, const std::string& name, const std::string& value)
{
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, value.empty() ? 1 : value.size());
    H5Tset_cset(type, H5T_CSET_UTF8);
    hid_t space = H5Screate(H5S_SCALAR);
    if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
    hid_t attr = H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
    check(H5Awrite(attr, type, value.empty() ? "" : value.c_str()), "string attribute");
    H5Aclose(attr);
    H5Sclose(space);
    H5Tclose(type);
}

void set_double_attr(hid_t obj, const std::string& name, double value)
{
    hid_t space = H5Screate(H5S_SCALAR);
    if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
    hid_t attr = H5Acreate2(obj, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
    check(H5Awrite(attr, H5T_NATIVE_DOUBLE, &value), "attribute");
    H5Aclose(attr);
    H5Sclose(space);
}

//! A chunked dataset of shape (0, dims...) growing along its first axis.
void create_growing(hid_t loc, const char* name, std::vector<hsize_t> tail, hsize_t chunk0)
{
    std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{chunk0};
    for (hsize_t t : tail) {
        dims.push_back(t);
        maxdims.push_back(t);
        chunk.push_back(t);
    }
    hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data());
    hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(plist, static_cast<int>(chunk.size()), chunk.data());
    hid_t d = H5Dcreate2(loc, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, plist, H5P_DEFAULT);
    if (d < 0) throw std::runtime_error(std::string("HDF5: cannot create dataset ") + name);
    H5Dclose(d);
    H5Pclose(plist);
    H5Sclose(space);
}

//! Append `rows` rows of `data` to a growing dataset.
void append(hid_t file, const std::string& path, const double* data, hsize_t rows)
{
    hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    hid_t space = H5Dget_space(d);
    const int rank = H5Sget_simple_extent_ndims(space);
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    H5Sclose(space);
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    start[0] = dims[0];
    count[0] = rows;
    dims[0] += rows;
    check(H5Dset_extent(d, dims.data()), "extend");
    space = H5Dget_space(d);
    H5Sselect_hyperslab(space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    hid_t mem = H5Screate_simple(rank, count.data(), nullptr);
    check(H5Dwrite(d, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, data), "append");
    H5Sclose(mem);
    H5Sclose(space);
    H5Dclose(d);
}

void write_array(hid_t loc, const char* name, const double* data, std::vector<hsize_t> dims)
{
    hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    hid_t d = H5Dcreate2(loc, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    check(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
    H5Dclose(d);
    H5Sclose(space);
}

std::string utc_now()
{
    char buf[64];
    std::time_t t = std::time(nullptr);
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S+00:00", std::gmtime(&t));
    return buf;
}
} // namespace

H5Writer::H5Writer(const std::string& path, const std::map<std::string, std::string>& string_attrs, int threads,
                   Index n_particles)
    : m_n(n_particles)
{
    m_file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (m_file < 0) throw std::runtime_error("cannot create HDF5 file " + path);
    const hid_t f = static_cast<hid_t>(m_file);
    set_string_attr(f, "schema", "vdwdrop-run/1");
    set_string_attr(f, "writer", "c++");
    set_string_attr(f, "started", utc_now());
    set_string_attr(f, "finished", "");
    set_string_attr(f, "status", "running");
    for (const auto& [k, v] : string_attrs) set_string_attr(f, k, v);
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t attr = H5Acreate2(f, "threads", H5T_NATIVE_INT, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(attr, H5T_NATIVE_INT, &threads);
    H5Aclose(attr);
    H5Sclose(space);
    hid_t ts = H5Gcreate2(f, "timeseries", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    for (const char* name : series_names) {
        create_growing(ts, name, {}, 1024);
        m_series.emplace_back(name);
    }
    H5Gclose(ts);
    hid_t fr = H5Gcreate2(f, "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t n = static_cast<hsize_t>(n_particles);
    create_growing(fr, "time", {}, 64);
    create_growing(fr, "positions", {n, 2}, 1);
    create_growing(fr, "velocities", {n, 2}, 1);
    create_growing(fr, "density", {n}, 1);
    create_growing(fr, "temperature", {n}, 1);
    H5Gclose(fr);
    H5Gclose(H5Gcreate2(f, "analysis", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Fflush(f, H5F_SCOPE_GLOBAL);
}

H5Writer::~H5Writer()
{
    if (m_file >= 0) close("incomplete");
}

void H5Writer::write_equilibrium(const Drop& drop, const std::map<std::string, double>& attrs)
{
    const hid_t f = static_cast<hid_t>(m_file);
    hid_t g = H5Gcreate2(f, "equilibrium", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t n = static_cast<hsize_t>(drop.size());
    write_array(g, "positions", drop.positions().data(), {n, 2});
    write_array(g, "velocities", drop.velocities().data(), {n, 2});
    write_array(g, "density", drop.density().data(), {n});
    write_array(g, "temperature", drop.temperature().data(), {n});
    write_array(g, "mass", drop.mass().data(), {n});
    for (const auto& [k, v] : attrs) set_double_attr(g, k, v);
    H5Gclose(g);
    H5Fflush(f, H5F_SCOPE_GLOBAL);
}

void H5Writer::append_sample(const std::map<std::string, double>& values)
{
    const hid_t f = static_cast<hid_t>(m_file);
    for (const std::string& name : m_series) {
        auto it = values.find(name);
        const double v = it == values.end() ? 0.0 / 0.0 : it->second;
        append(f, "timeseries/" + name, &v, 1);
    }
    ++m_samples;
    if (m_samples % 64 == 0) H5Fflush(f, H5F_SCOPE_GLOBAL);
}

void H5Writer::append_frame(double time, const Drop& drop)
{
    const hid_t f = static_cast<hid_t>(m_file);
    append(f, "frames/time", &time, 1);
    append(f, "frames/positions", drop.positions().data(), 1);
    append(f, "frames/velocities", drop.velocities().data(), 1);
    append(f, "frames/density", drop.density().data(), 1);
    append(f, "frames/temperature", drop.temperature().data(), 1);
    ++m_frames;
    H5Fflush(f, H5F_SCOPE_GLOBAL);
}

void H5Writer::close(const std::string& status)
{
    if (m_file < 0) return;
    const hid_t f = static_cast<hid_t>(m_file);
    set_string_attr(f, "finished", utc_now());
    set_string_attr(f, "status", status);
    H5Fclose(f);
    m_file = -1;
}

} // namespace vdwdrop
