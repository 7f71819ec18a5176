// The table as HDF5 (libhdf5's C API): /cases/<column> datasets with units and provenance
// attributes. Object modification times are not stored, so the same table gives the same bytes.
#include "bruce/campaign/campaign.hpp"
#include "bruce/common/error.hpp"
#include "bruce/version.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace bruce::campaign {

namespace {

struct H5Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

hid_t check(hid_t id, const char* what) {
  if (id < 0) throw H5Error(what);
  return id;
}
void check(herr_t e, const char* what) {
  if (e < 0) throw H5Error(what);
}

// An owned handle, closed by its own close function.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  Handle(hid_t i, herr_t (*c)(hid_t), const char* what) : id(check(i, what)), close(c) {}
  ~Handle() { close(id); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  operator hid_t() const { return id; }
};

void stringAttribute(hid_t obj, const char* name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "type");
  check(H5Tset_size(type, value.empty() ? 1 : value.size()), "string size");
  check(H5Tset_cset(type, H5T_CSET_UTF8), "string charset");
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "space");
  Handle attr(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, name);
  const std::string v = value.empty() ? std::string(1, '\0') : value;
  check(H5Awrite(attr, type, v.data()), name);
}

void stringListAttribute(hid_t obj, const char* name, const std::vector<std::string>& values) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "type");
  check(H5Tset_size(type, H5T_VARIABLE), "string size");
  check(H5Tset_cset(type, H5T_CSET_UTF8), "string charset");
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose, "space");
  Handle attr(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, name);
  std::vector<const char*> p;
  for (const auto& v : values) p.push_back(v.c_str());
  check(H5Awrite(attr, type, p.data()), name);
}

void writeFile(const Table& t, const Plan& p, const std::string& path) {
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose, "file properties");
  check(H5Pset_link_creation_order(fcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), "creation order");
  Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT), H5Fclose, "create the file");
  stringAttribute(file, "campaign", p.campaign.name);
  stringAttribute(file, "command", p.campaign.command);
  stringAttribute(file, "campaign_file", p.campaign.file);
  stringAttribute(file, "campaign_fingerprint", p.campaign.fingerprint);
  stringAttribute(file, "version", kVersion);
  stringAttribute(file, "cases_planned", std::to_string(p.cases.size()));
  stringAttribute(file, "cases_collected", std::to_string(t.rows.size()));
  Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, "group properties");
  check(H5Pset_link_creation_order(gcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), "creation order");
  Handle group(H5Gcreate2(file, "cases", H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose, "group /cases");
  std::vector<std::string> order;
  for (const auto& c : t.columns) order.push_back(c.name);
  stringListAttribute(group, "columns", order);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "dataset properties");
  check(H5Pset_obj_track_times(dcpl, 0), "track times");
  const hsize_t n = t.rows.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose, "space");
  for (const auto& c : t.columns) {
    if (c.numeric) {
      Handle ds(H5Dcreate2(group, c.name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                H5Dclose, "dataset");
      std::vector<double> v;
      for (const auto& cell : c.cells) v.push_back(cell.present ? cell.number : std::nan(""));
      if (n > 0) check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "write");
      stringAttribute(ds, "units", c.unit);
      stringAttribute(ds, "provenance", c.provenance + " (missing: NaN)");
    } else {
      Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "type");
      check(H5Tset_size(type, H5T_VARIABLE), "string size");
      check(H5Tset_cset(type, H5T_CSET_UTF8), "string charset");
      Handle ds(H5Dcreate2(group, c.name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose,
                "dataset");
      std::vector<const char*> v;
      for (const auto& cell : c.cells) v.push_back(cell.present ? cell.text.c_str() : "");
      if (n > 0) check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "write");
      stringAttribute(ds, "units", c.unit);
      stringAttribute(ds, "provenance", c.provenance + " (missing: empty)");
    }
  }
}

}  // namespace

void writeHdf5(const Table& t, const Plan& p, const std::string& path) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become one InputError, not a stack dump
  try {
    writeFile(t, p, tmp);
  } catch (const H5Error& e) {
    std::remove(tmp.c_str());
    throw InputError(path, "", std::string("cannot write the HDF5 table (") + e.what() + ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path, "", "cannot rename the temporary file into place");
  }
}

}  // namespace bruce::campaign
