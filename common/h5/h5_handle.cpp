// HDF5 C API behind the RAII wrappers of h5_handle.hpp. The library's automatic error printing is
// switched off; its error stack is turned into the text of H5Error instead.
#include "common/h5/h5_handle.hpp"

#include <hdf5.h>

#include <algorithm>
#include <type_traits>

namespace sj::h5 {
namespace {

static_assert(std::is_same_v<hid_t, Hid>, "h5_handle.hpp assumes hid_t == int64_t (HDF5 >= 1.10)");

// HDF5 prints a stack trace to stderr on every failed call unless told not to; we report errors
// ourselves, once, as one line.
void silence_hdf5() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

herr_t collect_error(unsigned n, const H5E_error2_t* e, void* out) {
  auto* descs = static_cast<std::vector<std::string>*>(out);
  if (!e->desc || !*e->desc) return 0;
  // Some HDF5 messages embed a ctime() newline; our errors are one line.
  std::string d = e->desc;
  for (char& c : d)
    if (c == '\n' || c == '\r') c = ' ';
  descs->push_back(std::move(d));
  (void)n;
  return 0;
}

// "what on name: outermost HDF5 message (innermost cause)", then clears the stack.
[[noreturn]] void fail(const std::string& what, const std::string& name) {
  std::vector<std::string> descs;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &descs);
  H5Eclear2(H5E_DEFAULT);
  std::string msg = what + " " + name;
  if (!descs.empty()) {
    msg += ": " + descs.front();
    if (descs.size() > 1 && descs.back() != descs.front()) msg += " (" + descs.back() + ")";
  }
  throw H5Error(msg);
}

Hid check(Hid id, const char* what, const std::string& name) {
  if (id < 0) fail(what, name);
  return id;
}

void check_status(herr_t s, const char* what, const std::string& name) {
  if (s < 0) fail(what, name);
}

std::string child_name(const std::string& parent, const std::string& child) {
  if (!parent.empty() && parent.back() == '/') return parent + child;
  return parent + "/" + child;
}

// Property lists that drop object modification times: identical content, identical bytes.
Handle untimed_plist(hid_t cls, const std::string& name) {
  Handle p(check(H5Pcreate(cls), "cannot create property list for", name), name);
  check_status(H5Pset_obj_track_times(p.id(), false), "cannot set property list for", name);
  return p;
}

Handle make_space(const std::vector<uint64_t>& dims, const std::string& name) {
  std::vector<hsize_t> d(dims.begin(), dims.end());
  return Handle(check(H5Screate_simple(int(d.size()), d.data(), nullptr),
                      "cannot create dataspace for", name),
                name);
}

uint64_t element_count(const std::vector<uint64_t>& dims) {
  uint64_t n = 1;
  for (auto d : dims) n *= d;
  return n;
}

// The most elements one read allocates for (1 GiB of doubles; a (N,2) dataset of 67 million
// disks, 16 times the spec's largest job). A file declares its datasets' sizes: a chunked dataset
// of (2^40, 2) that was never written is a few kB on disk, and libhdf5 would serve 16 TiB of fill
// values. The count is also checked for 64-bit overflow, which would make the buffer too small.
constexpr uint64_t kMaxReadElements = uint64_t(1) << 27;

uint64_t checked_element_count(const std::vector<uint64_t>& dims, const std::string& name) {
  uint64_t n = 1;
  for (auto d : dims) {
    if (d != 0 && n > kMaxReadElements / d)
      throw H5Error("dataset " + name + " declares more than " + std::to_string(kMaxReadElements) +
                    " elements, more than this reader accepts");
    n *= d;
  }
  return n;
}

// HDF5 reads (and decompresses) a chunked dataset a whole chunk at a time, and a file may declare
// chunks of up to 4 GiB over a few bytes of data (found by fuzz_h5_file: a 4 GiB allocation inside
// H5Dread). Chunks beyond kMaxChunkBytes are refused before the read; writers of this project and
// h5py's automatic chunking use chunks of at most a few MiB.
constexpr double kMaxChunkBytes = 256.0 * 1024 * 1024;
void check_chunk_size(const Handle& ds, size_t element_bytes) {
  Handle plist(check(H5Dget_create_plist(ds.id()), "cannot read the layout of", ds.name()),
               ds.name());
  if (H5Pget_layout(plist.id()) != H5D_CHUNKED) return;
  hsize_t chunk[H5S_MAX_RANK];
  const int rank = H5Pget_chunk(plist.id(), H5S_MAX_RANK, chunk);
  if (rank < 0) {
    H5Eclear2(H5E_DEFAULT);
    throw H5Error("cannot read the chunk shape of dataset " + ds.name());
  }
  double bytes = double(element_bytes);
  for (int k = 0; k < rank; ++k) bytes *= double(chunk[k]);
  if (bytes > kMaxChunkBytes)
    throw H5Error("dataset " + ds.name() + " declares chunks of " +
                  std::to_string(bytes / 1048576.0) +
                  " MiB, more than the 256 MiB this reader accepts");
}

// Attributes we read are single values; a string attribute holding an array would make H5Aread
// write past the one value's buffer.
void require_scalar_attr(hid_t attr, const std::string& name) {
  Handle space(check(H5Aget_space(attr), "cannot read dataspace of attribute", name), name);
  if (H5Sget_simple_extent_npoints(space.id()) != 1)
    throw H5Error("attribute " + name + " must be a scalar");
}

template <typename T>
void write_dataset(const Handle& loc, const std::string& child, const std::vector<T>& data,
                   const std::vector<uint64_t>& dims, hid_t file_type, hid_t mem_type) {
  const std::string name = child_name(loc.name(), child);
  if (element_count(dims) != data.size())
    throw H5Error("internal: dataset " + name + " data size does not match its dims");
  Handle space = make_space(dims, name);
  Handle dcpl = untimed_plist(H5P_DATASET_CREATE, name);
  Handle ds(check(H5Dcreate2(loc.id(), child.c_str(), file_type, space.id(), H5P_DEFAULT, dcpl.id(),
                             H5P_DEFAULT),
                  "cannot create dataset", name),
            name);
  if (data.empty()) return;  // a zero-size dataset has nothing to write
  check_status(H5Dwrite(ds.id(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
               "cannot write dataset", name);
}

ValueClass classify(hid_t type) {
  switch (H5Tget_class(type)) {
    case H5T_FLOAT:
      return ValueClass::kFloat;
    case H5T_INTEGER:
      return ValueClass::kInteger;
    case H5T_STRING:
      return ValueClass::kString;
    default:
      return ValueClass::kOther;
  }
}

// A number type's size comes from the file, and HDF5 converts through buffers of that size per
// element: a mutated float type of about 400 MB an element made H5Dread allocate 4 GiB for a
// (5, 2) dataset (found by fuzz_h5_file). Numbers of more than 16 bytes are refused.
void require_number_size(hid_t type, const std::string& what) {
  const size_t bytes = H5Tget_size(type);
  if (bytes == 0 || bytes > 16)
    throw H5Error(what + " has numbers of " + std::to_string(bytes) +
                  " bytes; at most 16 are accepted");
}

const char* class_text(ValueClass c) {
  switch (c) {
    case ValueClass::kFloat:
      return "floating-point";
    case ValueClass::kInteger:
      return "integer";
    case ValueClass::kString:
      return "string";
    default:
      return "non-numeric";
  }
}

Handle open_dataset(const Handle& loc, const std::string& child) {
  const std::string name = child_name(loc.name(), child);
  htri_t exists = H5Lexists(loc.id(), child.c_str(), H5P_DEFAULT);
  if (exists <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw H5Error("missing dataset " + name);
  }
  return Handle(check(H5Dopen2(loc.id(), child.c_str(), H5P_DEFAULT), "cannot open dataset", name),
                name);
}

std::vector<uint64_t> dims_of(const Handle& ds) {
  Handle space(check(H5Dget_space(ds.id()), "cannot read dataspace of", ds.name()), ds.name());
  int rank = H5Sget_simple_extent_ndims(space.id());
  if (rank < 0) fail("cannot read rank of", ds.name());
  std::vector<hsize_t> d(size_t(rank), 0);
  if (rank > 0)
    check_status(H5Sget_simple_extent_dims(space.id(), d.data(), nullptr) < 0 ? -1 : 0,
                 "cannot read dims of", ds.name());
  return std::vector<uint64_t>(d.begin(), d.end());
}

template <typename T>
Array<T> read_dataset(const Handle& loc, const std::string& child, int rank, ValueClass want,
                      hid_t mem_type) {
  Handle ds = open_dataset(loc, child);
  Handle type(check(H5Dget_type(ds.id()), "cannot read type of", ds.name()), ds.name());
  ValueClass got = classify(type.id());
  if (got != want)
    throw H5Error("dataset " + ds.name() + " must hold " + class_text(want) + " values, found " +
                  class_text(got));
  require_number_size(type.id(), "dataset " + ds.name());
  Array<T> a;
  a.dims = dims_of(ds);
  if (int(a.dims.size()) != rank)
    throw H5Error("dataset " + ds.name() + " must have rank " + std::to_string(rank) + ", found " +
                  std::to_string(a.dims.size()));
  a.data.resize(checked_element_count(a.dims, ds.name()));
  const size_t element_bytes = std::max<size_t>(H5Tget_size(type.id()), sizeof(T));
  check_chunk_size(ds, element_bytes);
  if (!a.data.empty())
    check_status(H5Dread(ds.id(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.data.data()),
                 "cannot read dataset", ds.name());
  return a;
}

// The object attributes live on: this group, or a dataset member of it.
Handle attr_owner(const Handle& g, const std::string& dataset) {
  if (dataset.empty()) {
    hid_t id = g.id();
    check_status(H5Iinc_ref(id) < 0 ? -1 : 0, "cannot reference", g.name());
    return Handle(id, g.name());
  }
  return open_dataset(g, dataset);
}

Handle open_attr(const Handle& owner, const std::string& key) {
  const std::string name = owner.name() + "@" + key;
  htri_t exists = H5Aexists(owner.id(), key.c_str());
  if (exists <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw H5Error("missing attribute " + name);
  }
  return Handle(check(H5Aopen(owner.id(), key.c_str(), H5P_DEFAULT), "cannot open attribute", name),
                name);
}

template <typename T>
void write_scalar_attr(const Handle& owner, const std::string& key, const T& v, hid_t file_type,
                       hid_t mem_type) {
  const std::string name = owner.name() + "@" + key;
  if (H5Aexists(owner.id(), key.c_str()) > 0)
    check_status(H5Adelete(owner.id(), key.c_str()), "cannot replace attribute", name);
  Handle space(check(H5Screate(H5S_SCALAR), "cannot create dataspace for", name), name);
  Handle a(
      check(H5Acreate2(owner.id(), key.c_str(), file_type, space.id(), H5P_DEFAULT, H5P_DEFAULT),
            "cannot create attribute", name),
      name);
  check_status(H5Awrite(a.id(), mem_type, &v), "cannot write attribute", name);
}

// Scalar numeric attribute; the stored class must match (no silent int <-> float guessing).
template <typename T>
T read_scalar_attr(const Handle& owner, const std::string& key, ValueClass want, hid_t mem_type) {
  Handle a = open_attr(owner, key);
  Handle type(check(H5Aget_type(a.id()), "cannot read type of attribute", a.name()), a.name());
  ValueClass got = classify(type.id());
  if (got != want)
    throw H5Error("attribute " + a.name() + " must be " + class_text(want) + ", found " +
                  class_text(got));
  require_scalar_attr(a.id(), a.name());
  require_number_size(type.id(), "attribute " + a.name());
  T v{};
  check_status(H5Aread(a.id(), mem_type, &v), "cannot read attribute", a.name());
  return v;
}

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}

herr_t collect_attr_name(hid_t, const char* name, const H5A_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}

}  // namespace

Handle::Handle(Hid id, std::string name) : id_(id), name_(std::move(name)) {}
Handle::Handle(Handle&& o) noexcept : id_(o.id_), name_(std::move(o.name_)) { o.id_ = -1; }
Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    close();
    id_ = o.id_;
    name_ = std::move(o.name_);
    o.id_ = -1;
  }
  return *this;
}
Handle::~Handle() { close(); }

void Handle::close() noexcept {
  if (id_ < 0) return;
  // Destructors must not throw: a failed close only loses what the error path reports anyway.
  switch (H5Iget_type(id_)) {
    case H5I_FILE:
      H5Fclose(id_);
      break;
    case H5I_GROUP:
      H5Gclose(id_);
      break;
    case H5I_DATASET:
      H5Dclose(id_);
      break;
    case H5I_ATTR:
      H5Aclose(id_);
      break;
    case H5I_DATASPACE:
      H5Sclose(id_);
      break;
    case H5I_DATATYPE:
      H5Tclose(id_);
      break;
    case H5I_GENPROP_LST:
      H5Pclose(id_);
      break;
    default:
      H5Idec_ref(id_);
      break;
  }
  H5Eclear2(H5E_DEFAULT);
  id_ = -1;
}

Group Group::create_group(const std::string& child) {
  const std::string name = child_name(h_.name(), child);
  Handle gcpl = untimed_plist(H5P_GROUP_CREATE, name);
  return Group(Handle(check(H5Gcreate2(h_.id(), child.c_str(), H5P_DEFAULT, gcpl.id(), H5P_DEFAULT),
                            "cannot create group", name),
                      name));
}

Group Group::open_group(const std::string& child) const {
  const std::string name = child_name(h_.name(), child);
  if (!has(child)) throw H5Error("missing group " + name);
  return Group(Handle(
      check(H5Gopen2(h_.id(), child.c_str(), H5P_DEFAULT), "cannot open group", name), name));
}

bool Group::has(const std::string& child) const {
  htri_t r = H5Lexists(h_.id(), child.c_str(), H5P_DEFAULT);
  if (r < 0) H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

std::vector<std::string> Group::member_names() const {
  std::vector<std::string> names;
  check_status(H5Literate(h_.id(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_name, &names),
               "cannot list members of", h_.name());
  return names;
}

bool Group::is_dataset(const std::string& child) const {
  if (!has(child)) return false;
  // H5Oopen + H5Iget_type instead of H5Oget_info: the same call in HDF5 1.10, 1.12 and 1.14.
  const std::string name = child_name(h_.name(), child);
  Handle obj(check(H5Oopen(h_.id(), child.c_str(), H5P_DEFAULT), "cannot open", name), name);
  return H5Iget_type(obj.id()) == H5I_DATASET;
}

void Group::write_f64(const std::string& child, const std::vector<double>& data,
                      const std::vector<uint64_t>& dims) {
  write_dataset(h_, child, data, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
}

void Group::write_i64(const std::string& child, const std::vector<int64_t>& data,
                      const std::vector<uint64_t>& dims) {
  write_dataset(h_, child, data, dims, H5T_STD_I64LE, H5T_NATIVE_INT64);
}

Array<double> Group::read_f64(const std::string& child, int rank) const {
  return read_dataset<double>(h_, child, rank, ValueClass::kFloat, H5T_NATIVE_DOUBLE);
}

Array<int64_t> Group::read_i64(const std::string& child, int rank) const {
  return read_dataset<int64_t>(h_, child, rank, ValueClass::kInteger, H5T_NATIVE_INT64);
}

ValueClass Group::dataset_class(const std::string& child) const {
  Handle ds = open_dataset(h_, child);
  Handle type(check(H5Dget_type(ds.id()), "cannot read type of", ds.name()), ds.name());
  return classify(type.id());
}

std::vector<uint64_t> Group::dataset_dims(const std::string& child) const {
  return dims_of(open_dataset(h_, child));
}

void Group::set_attr(const std::string& key, double v, const std::string& dataset) {
  write_scalar_attr(attr_owner(h_, dataset), key, v, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
}

void Group::set_attr(const std::string& key, int64_t v, const std::string& dataset) {
  write_scalar_attr(attr_owner(h_, dataset), key, v, H5T_STD_I64LE, H5T_NATIVE_INT64);
}

// Strings are stored as fixed-length, null-terminated UTF-8: h5dump shows them as plain text
// and no variable-length heap is needed.
void Group::set_attr(const std::string& key, const std::string& v, const std::string& dataset) {
  Handle owner = attr_owner(h_, dataset);
  const std::string name = owner.name() + "@" + key;
  if (H5Aexists(owner.id(), key.c_str()) > 0)
    check_status(H5Adelete(owner.id(), key.c_str()), "cannot replace attribute", name);
  Handle type(check(H5Tcopy(H5T_C_S1), "cannot create string type for", name), name);
  check_status(H5Tset_size(type.id(), v.size() + 1), "cannot size string type for", name);
  check_status(H5Tset_strpad(type.id(), H5T_STR_NULLTERM), "cannot set string padding for", name);
  check_status(H5Tset_cset(type.id(), H5T_CSET_UTF8), "cannot set string charset for", name);
  Handle space(check(H5Screate(H5S_SCALAR), "cannot create dataspace for", name), name);
  Handle a(
      check(H5Acreate2(owner.id(), key.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT),
            "cannot create attribute", name),
      name);
  check_status(H5Awrite(a.id(), type.id(), v.c_str()), "cannot write attribute", name);
}

bool Group::has_attr(const std::string& key, const std::string& dataset) const {
  Handle owner = attr_owner(h_, dataset);
  htri_t r = H5Aexists(owner.id(), key.c_str());
  if (r < 0) H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

double Group::attr_f64(const std::string& key, const std::string& dataset) const {
  return read_scalar_attr<double>(attr_owner(h_, dataset), key, ValueClass::kFloat,
                                  H5T_NATIVE_DOUBLE);
}

int64_t Group::attr_i64(const std::string& key, const std::string& dataset) const {
  return read_scalar_attr<int64_t>(attr_owner(h_, dataset), key, ValueClass::kInteger,
                                   H5T_NATIVE_INT64);
}

std::string Group::attr_string(const std::string& key, const std::string& dataset) const {
  Handle a = open_attr(attr_owner(h_, dataset), key);
  Handle type(check(H5Aget_type(a.id()), "cannot read type of attribute", a.name()), a.name());
  if (classify(type.id()) != ValueClass::kString)
    throw H5Error("attribute " + a.name() + " must be a string");
  require_scalar_attr(a.id(), a.name());
  if (H5Tis_variable_str(type.id()) > 0) {
    // Written by another tool (h5py writes variable-length strings by default).
    char* p = nullptr;
    Handle mem(check(H5Tcopy(H5T_C_S1), "cannot create string type for", a.name()), a.name());
    check_status(H5Tset_size(mem.id(), H5T_VARIABLE), "cannot size string type for", a.name());
    // Same character set as stored: libhdf5 has no UTF-8 <-> ASCII conversion, and h5py writes
    // UTF-8 (reading its strings failed with "no appropriate function for conversion path").
    check_status(H5Tset_cset(mem.id(), H5Tget_cset(type.id())), "cannot set string charset for",
                 a.name());
    check_status(H5Aread(a.id(), mem.id(), &p), "cannot read attribute", a.name());
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  size_t n = H5Tget_size(type.id());
  std::string s(n, '\0');
  check_status(H5Aread(a.id(), type.id(), s.data()), "cannot read attribute", a.name());
  s.resize(std::min(s.find('\0'), s.size()));
  return s;
}

ValueClass Group::attr_class(const std::string& key, const std::string& dataset) const {
  Handle a = open_attr(attr_owner(h_, dataset), key);
  Handle type(check(H5Aget_type(a.id()), "cannot read type of attribute", a.name()), a.name());
  return classify(type.id());
}

std::vector<std::string> Group::attr_names(const std::string& dataset) const {
  Handle owner = attr_owner(h_, dataset);
  std::vector<std::string> names;
  hsize_t idx = 0;
  check_status(H5Aiterate2(owner.id(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attr_name, &names),
               "cannot list attributes of", owner.name());
  return names;
}

File File::create(const std::string& path) {
  silence_hdf5();
  Handle fcpl = untimed_plist(H5P_FILE_CREATE, path);
  Handle f(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.id(), H5P_DEFAULT),
                 "cannot create HDF5 file", path),
           path + ":");
  return File(std::move(f), path);
}

File File::open_read(const std::string& path) {
  silence_hdf5();
  htri_t is_h5 = H5Fis_hdf5(path.c_str());
  if (is_h5 == 0) {
    H5Eclear2(H5E_DEFAULT);
    throw H5Error("cannot open HDF5 file " + path + ": not an HDF5 file");
  }
  Handle f(check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "cannot open HDF5 file", path),
           path + ":");
  return File(std::move(f), path);
}

void File::flush() {
  check_status(H5Fflush(h_.id(), H5F_SCOPE_GLOBAL), "cannot flush HDF5 file", path_);
}

}  // namespace sj::h5
