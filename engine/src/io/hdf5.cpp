#include "quicksand/io/hdf5.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace qs::h5 {

namespace {

// HDF5 prints its own error stacks by default; we report through exceptions.
struct SilenceHdf5 {
  SilenceHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
} silence_hdf5;

void check(herr_t status, const std::string& what) {
  if (status < 0) throw Error("hdf5: " + what);
}

std::string dims_text(const std::vector<hsize_t>& d) {
  std::string s = "(";
  for (std::size_t i = 0; i < d.size(); ++i) s += (i ? " x " : "") + std::to_string(d[i]);
  return s + ")";
}

// Bytes a deflated dataset's chunk holds at most: the whole of a snapshot's
// arrays up to ~20 000 spheres, and within HDF5's default chunk cache (1 MiB)
// when a reader takes part of a dataset.
constexpr hsize_t kChunkBytes = hsize_t(512) << 10;
// zlib's level: 4 gives nearly the size of 9 at a fraction of its time.
constexpr unsigned kDeflateLevel = 4;

bool deflate_available() {
  static const bool available = [] {
    unsigned config = 0;
    return H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0 && H5Zget_filter_info(H5Z_FILTER_DEFLATE, &config) >= 0 &&
           (config & H5Z_FILTER_CONFIG_ENCODE_ENABLED) != 0;
  }();
  return available;
}

// The dataset's creation properties: chunked and deflated, or the default
// (contiguous) for an empty dataset or a library without deflate, whose
// readers need nothing else.
Handle creation_properties(hid_t type, const std::vector<hsize_t>& dims, Storage storage, const std::string& name) {
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (dcpl.id() < 0) throw Error("hdf5: cannot create the properties of dataset " + name);
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (storage != Storage::deflated || total == 0 || dims.empty() || !deflate_available()) return dcpl;
  // Whole rows (the first dimension split), as many as fit in kChunkBytes.
  hsize_t row_bytes = H5Tget_size(type);
  for (std::size_t k = 1; k < dims.size(); ++k) row_bytes *= dims[k];
  std::vector<hsize_t> chunk = dims;
  chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], kChunkBytes / std::max<hsize_t>(1, row_bytes)));
  check(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), "cannot chunk dataset " + name);
  check(H5Pset_shuffle(dcpl), "cannot set the shuffle filter of dataset " + name);
  check(H5Pset_deflate(dcpl, kDeflateLevel), "cannot set the deflate filter of dataset " + name);
  return dcpl;
}

void write_array(hid_t parent, const std::string& name, hid_t type, const void* data,
                 const std::vector<hsize_t>& dims, const std::string* units, Storage storage) {
  if (units && units->empty()) throw Error("internal error: dataset " + name + " written without units");
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  if (space.id() < 0) throw Error("hdf5: cannot create dataspace for " + name);
  const Handle dcpl = creation_properties(type, dims, storage, name);
  Handle set(H5Dcreate2(parent, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  if (set.id() < 0) throw Error("hdf5: cannot create dataset " + name);
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total > 0) check(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "cannot write " + name);
  if (units) write_attr(set, "units", *units);
}

// What a reader accepts for a dataset or attribute of doubles or integers:
// standard IEEE floats (for doubles) or standard integers (for integers), so
// an int dataset where doubles are expected, a string or a compound is an
// error, not a silent conversion.
enum class Kind { real, integer };

const char* kind_text(Kind kind) { return kind == Kind::real ? "floating-point" : "integer"; }

bool is_standard_type(hid_t type, Kind kind) {
  const H5T_class_t cls = H5Tget_class(type);
  if (kind == Kind::real) {
    if (cls != H5T_FLOAT) return false;
    for (hid_t t : {H5T_IEEE_F32LE, H5T_IEEE_F32BE, H5T_IEEE_F64LE, H5T_IEEE_F64BE})
      if (H5Tequal(type, t) > 0) return true;
    return false;
  }
  if (cls != H5T_INTEGER) return false;
  for (hid_t t : {H5T_STD_I8LE, H5T_STD_I8BE, H5T_STD_U8LE, H5T_STD_U8BE, H5T_STD_I16LE, H5T_STD_I16BE,
                  H5T_STD_U16LE, H5T_STD_U16BE, H5T_STD_I32LE, H5T_STD_I32BE, H5T_STD_U32LE, H5T_STD_U32BE,
                  H5T_STD_I64LE, H5T_STD_I64BE, H5T_STD_U64LE, H5T_STD_U64BE})
    if (H5Tequal(type, t) > 0) return true;
  return false;
}

std::string type_text(hid_t type) {
  switch (H5Tget_class(type)) {
    case H5T_INTEGER: return "integer";
    case H5T_FLOAT: return is_standard_type(type, Kind::real) ? "floating-point" : "non-IEEE floating-point";
    case H5T_STRING: return "string";
    case H5T_COMPOUND: return "compound";
    case H5T_ENUM: return "enum";
    case H5T_ARRAY: return "array";
    case H5T_VLEN: return "variable-length";
    case H5T_BITFIELD: return "bitfield";
    case H5T_OPAQUE: return "opaque";
    case H5T_REFERENCE: return "reference";
    default: return "unknown";
  }
}

// Dimensions of a simple dataspace (scalar: rank 0); a null dataspace is an error.
std::vector<hsize_t> space_dims(hid_t space, const std::string& what) {
  if (space < 0) throw Error("sample: cannot read the dataspace of " + what);
  const H5S_class_t cls = H5Sget_simple_extent_type(space);
  if (cls != H5S_SIMPLE && cls != H5S_SCALAR) throw Error("sample: " + what + " has an empty (null) dataspace");
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0 || rank > H5S_MAX_RANK) throw Error("sample: bad dataspace for " + what);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space, dims.data(), nullptr) < 0)
    throw Error("sample: bad dataspace for " + what);
  return dims;
}

// Most values one dataset may hold (2^34: 128 GiB of doubles); beyond it a
// product of dimensions could overflow.
constexpr hsize_t kMaxElements = hsize_t(1) << 34;
// Largest HDF5 chunk the reader accepts (HDF5 reads whole chunks into memory).
constexpr hsize_t kMaxChunkBytes = hsize_t(64) << 20;
// Deflate cannot compress more than about 1032:1.
constexpr hsize_t kMaxCompression = 1100;

// Checks a dataset before anything is allocated for it: type, layout, filters
// and that the file really holds the claimed data (a tiny file claiming a
// billion elements, read through fill values, must not allocate gigabytes).
void check_dataset(hid_t set, const std::string& name, Kind kind, hsize_t elements) {
  Handle ftype(H5Dget_type(set), H5Tclose);
  if (ftype.id() < 0) throw Error("sample: cannot read the type of dataset " + name);
  if (!is_standard_type(ftype, kind))
    throw Error("sample: dataset " + name + " has " + type_text(ftype) + " values, expected " + kind_text(kind));
  Handle dcpl(H5Dget_create_plist(set), H5Pclose);
  if (dcpl.id() < 0) throw Error("sample: cannot read the layout of dataset " + name);
  const H5D_layout_t layout = H5Pget_layout(dcpl);
  if (layout != H5D_COMPACT && layout != H5D_CONTIGUOUS && layout != H5D_CHUNKED)
    throw Error("sample: dataset " + name + " has an unsupported (virtual or unknown) storage layout");
  if (H5Pget_external_count(dcpl) != 0)
    throw Error("sample: dataset " + name + " keeps its data in an external file (not allowed in a sample)");
  const int nfilters = H5Pget_nfilters(dcpl);
  if (nfilters < 0) throw Error("sample: cannot read the filters of dataset " + name);
  for (int f = 0; f < nfilters; ++f) {
    unsigned flags = 0;
    std::size_t nvalues = 0;
    const H5Z_filter_t id = H5Pget_filter2(dcpl, static_cast<unsigned>(f), &flags, &nvalues, nullptr, 0,
                                           nullptr, nullptr);
    if (id != H5Z_FILTER_DEFLATE && id != H5Z_FILTER_SHUFFLE && id != H5Z_FILTER_FLETCHER32)
      throw Error("sample: dataset " + name + " uses unsupported HDF5 filter " + std::to_string(id) +
                  " (only deflate, shuffle and fletcher32)");
  }
  const std::size_t elem_size = H5Tget_size(ftype);
  if (layout == H5D_CHUNKED) {
    const int rank = H5Pget_chunk(dcpl, 0, nullptr);
    if (rank < 1 || rank > H5S_MAX_RANK) throw Error("sample: dataset " + name + " has bad chunk dimensions");
    std::vector<hsize_t> chunk(static_cast<std::size_t>(rank));
    if (H5Pget_chunk(dcpl, rank, chunk.data()) != rank)
      throw Error("sample: dataset " + name + " has bad chunk dimensions");
    hsize_t bytes = elem_size;
    for (hsize_t c : chunk) {
      if (c == 0 || bytes > kMaxChunkBytes / c)
        throw Error("sample: dataset " + name + " has chunks larger than " +
                    std::to_string(kMaxChunkBytes >> 20) + " MiB");
      bytes *= c;
    }
  }
  // elements <= kMaxElements and elem_size <= 8 (standard types): no overflow.
  const hsize_t raw = elements * elem_size;
  const hsize_t stored = H5Dget_storage_size(set);
  // A corrupt chunk index can claim gigabytes for a few values; HDF5 would
  // allocate the claimed chunk size before finding the file too short.
  hsize_t file_size = 0;
  {
    Handle file(H5Iget_file_id(set), H5Fclose);
    if (file.id() < 0 || H5Fget_filesize(file, &file_size) < 0)
      throw Error("sample: cannot read the size of the file holding dataset " + name);
  }
  if (stored > file_size)
    throw Error("sample: dataset " + name + " claims " + std::to_string(stored) +
                " bytes of storage, more than the whole file (" + std::to_string(file_size) + " bytes)");
  const bool complete = nfilters == 0 ? stored >= raw : (raw == 0 || (stored > 0 && raw / kMaxCompression <= stored));
  if (!complete)
    throw Error("sample: dataset " + name + " claims " + std::to_string(elements) + " values (" +
                std::to_string(raw) + " bytes) but the file stores only " + std::to_string(stored) + " bytes");
}

template <class T>
std::vector<T> read_array(hid_t parent, const std::string& name, hid_t type, Kind kind,
                          const std::vector<hsize_t>& expected) {
  if (!exists(parent, name)) throw Error("sample: missing dataset " + name);
  Handle set(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (set.id() < 0) throw Error("sample: cannot open dataset " + name);
  const std::vector<hsize_t> dims = space_dims(Handle(H5Dget_space(set), H5Sclose), "dataset " + name);
  if (dims != expected)
    throw Error("sample: dataset " + name + " has shape " + dims_text(dims) + ", expected " +
                dims_text(expected));
  hsize_t total = 1;
  for (hsize_t d : dims) {
    if (d != 0 && total > kMaxElements / d)
      throw Error("sample: dataset " + name + " has shape " + dims_text(dims) + ", too large to read");
    total *= d;
  }
  check_dataset(set, name, kind, total);
  std::vector<T> out(total);
  if (total > 0)
    check(H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), "cannot read dataset " + name);
  return out;
}

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    if (id_ >= 0 && close_) close_(id_);
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
  }
  return *this;
}

Handle::~Handle() {
  if (id_ >= 0 && close_) close_(id_);
}

MemoryFile::MemoryFile() {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // Grown in 8 MiB steps; no backing store: the image is all there is.
  if (fapl.id() < 0 || H5Pset_fapl_core(fapl, std::size_t(8) << 20, 0) < 0)
    throw Error("hdf5: cannot set up an in-memory file");
  // Chunk B-tree nodes of 2 entries, not 64: a deflated dataset of one
  // chunk (a snapshot's array) then carries ~100 bytes of index, not ~2.5 KB,
  // which would eat what deflate saves on a small sample's arrays. (HDF5
  // 1.10's format needs no B-tree for one chunk, but the images HDF5 1.10.8
  // makes of open files in that format do not open.)
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  if (fcpl.id() < 0 || H5Pset_istore_k(fcpl, 1) < 0) throw Error("hdf5: cannot set up an in-memory file");
  file_ = Handle(H5Fcreate("quicksand-memory-file", H5F_ACC_TRUNC, fcpl, fapl), H5Fclose);
  if (file_.id() < 0) throw Error("hdf5: cannot create an in-memory file");
}

std::vector<unsigned char> MemoryFile::bytes() const {
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "cannot flush an in-memory file");
  const ssize_t size = H5Fget_file_image(file_, nullptr, 0);
  if (size < 0) throw Error("hdf5: cannot size an in-memory file");
  std::vector<unsigned char> image(static_cast<std::size_t>(size));
  if (H5Fget_file_image(file_, image.data(), image.size()) != size)
    throw Error("hdf5: cannot copy an in-memory file");
  return image;
}

Handle create_file(const std::string& path) {
  Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (f.id() < 0) throw Error("cannot create file " + path);
  return f;
}

Handle open_file(const std::string& path) {
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw Error("cannot open " + path + ": missing, unreadable or not an HDF5 file");
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (f.id() < 0) throw Error("cannot open " + path + ": corrupt or truncated HDF5 file");
  return f;
}

Handle create_group(hid_t parent, const std::string& name) {
  Handle g(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (g.id() < 0) throw Error("hdf5: cannot create group " + name);
  return g;
}

Handle open_group(hid_t parent, const std::string& name) {
  if (!exists(parent, name)) throw Error("sample: missing group /" + name);
  Handle g(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), H5Gclose);
  if (g.id() < 0) throw Error("sample: cannot open group /" + name);
  return g;
}

bool exists(hid_t parent, const std::string& path) {
  // Check each component so a missing intermediate group is not an error.
  std::string partial;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t slash = path.find('/', start);
    partial = path.substr(0, slash);
    if (H5Lexists(parent, partial.c_str(), H5P_DEFAULT) <= 0) return false;
    H5L_info_t info;
    if (H5Lget_info(parent, partial.c_str(), &info, H5P_DEFAULT) < 0) return false;
    if (info.type != H5L_TYPE_HARD && info.type != H5L_TYPE_SOFT)
      throw Error("sample: " + partial + " is an external or user-defined link (not allowed in a sample)");
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return true;
}

void write_doubles(hid_t parent, const std::string& name, const double* data,
                   const std::vector<hsize_t>& dims, const std::string& units, Storage storage) {
  write_array(parent, name, H5T_NATIVE_DOUBLE, data, dims, &units, storage);
}
void write_int64s(hid_t parent, const std::string& name, const std::int64_t* data,
                  const std::vector<hsize_t>& dims, const std::string& units, Storage storage) {
  write_array(parent, name, H5T_NATIVE_INT64, data, dims, &units, storage);
}
void write_int8s(hid_t parent, const std::string& name, const std::int8_t* data,
                 const std::vector<hsize_t>& dims, const std::string& units, Storage storage) {
  write_array(parent, name, H5T_NATIVE_INT8, data, dims, &units, storage);
}
void write_doubles(hid_t parent, const std::string& name, const double* data,
                   const std::vector<hsize_t>& dims) {
  write_array(parent, name, H5T_NATIVE_DOUBLE, data, dims, nullptr, Storage::contiguous);
}
void write_int64s(hid_t parent, const std::string& name, const std::int64_t* data,
                  const std::vector<hsize_t>& dims) {
  write_array(parent, name, H5T_NATIVE_INT64, data, dims, nullptr, Storage::contiguous);
}
void write_int8s(hid_t parent, const std::string& name, const std::int8_t* data,
                 const std::vector<hsize_t>& dims) {
  write_array(parent, name, H5T_NATIVE_INT8, data, dims, nullptr, Storage::contiguous);
}

std::vector<hsize_t> dims_of(hid_t parent, const std::string& name) {
  if (!exists(parent, name)) throw Error("sample: missing dataset " + name);
  Handle set(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (set.id() < 0) throw Error("sample: cannot open dataset " + name);
  return space_dims(Handle(H5Dget_space(set), H5Sclose), "dataset " + name);
}

hsize_t length_of(hid_t parent, const std::string& name) {
  const auto dims = dims_of(parent, name);
  if (dims.size() != 1)
    throw Error("sample: dataset " + name + " has shape " + dims_text(dims) + ", expected one dimension");
  return dims[0];
}

std::vector<double> read_doubles(hid_t parent, const std::string& name,
                                 const std::vector<hsize_t>& expected_dims) {
  auto v = read_array<double>(parent, name, H5T_NATIVE_DOUBLE, Kind::real, expected_dims);
  for (double x : v)
    if (!std::isfinite(x)) throw Error("sample: dataset " + name + " holds NaN or infinite values");
  return v;
}
std::vector<std::int64_t> read_int64s(hid_t parent, const std::string& name,
                                      const std::vector<hsize_t>& expected_dims) {
  return read_array<std::int64_t>(parent, name, H5T_NATIVE_INT64, Kind::integer, expected_dims);
}
std::vector<std::int8_t> read_int8s(hid_t parent, const std::string& name,
                                    const std::vector<hsize_t>& expected_dims) {
  return read_array<std::int8_t>(parent, name, H5T_NATIVE_INT8, Kind::integer, expected_dims);
}

namespace {
void write_scalar_attr(hid_t obj, const std::string& name, hid_t type, const void* value) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (attr.id() < 0) throw Error("hdf5: cannot create attribute " + name);
  check(H5Awrite(attr, type, value), "cannot write attribute " + name);
}

Handle open_attr(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) throw Error("sample: missing attribute " + name);
  Handle attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
  if (attr.id() < 0) throw Error("sample: cannot open attribute " + name);
  // One value: reading a many-valued attribute into a scalar would overflow it.
  Handle space(H5Aget_space(attr), H5Sclose);
  const auto dims = space_dims(space, "attribute " + name);
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total != 1)
    throw Error("sample: attribute " + name + " has shape " + dims_text(dims) + ", expected a single value");
  return attr;
}

// A numeric attribute of an accepted type (an integer is fine where a double is expected).
Handle open_numeric_attr(hid_t obj, const std::string& name, Kind kind) {
  Handle attr = open_attr(obj, name);
  Handle ftype(H5Aget_type(attr), H5Tclose);
  if (ftype.id() < 0) throw Error("sample: cannot read the type of attribute " + name);
  const bool ok = is_standard_type(ftype, kind) || (kind == Kind::real && is_standard_type(ftype, Kind::integer));
  if (!ok)
    throw Error("sample: attribute " + name + " has a " + type_text(ftype) + " value, expected " + kind_text(kind));
  return attr;
}

constexpr std::size_t kMaxStringAttr = std::size_t(16) << 20;

}  // namespace

void write_attr(hid_t obj, const std::string& name, double value) {
  write_scalar_attr(obj, name, H5T_NATIVE_DOUBLE, &value);
}
void write_attr(hid_t obj, const std::string& name, std::int64_t value) {
  write_scalar_attr(obj, name, H5T_NATIVE_INT64, &value);
}
void write_attr(hid_t obj, const std::string& name, const std::string& value) {
  // Variable-length UTF-8 string: h5py reads it as str.
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  const char* p = value.c_str();
  write_scalar_attr(obj, name, type, &p);
}

bool has_attr(hid_t obj, const std::string& name) { return H5Aexists(obj, name.c_str()) > 0; }

double read_attr_double(hid_t obj, const std::string& name) {
  Handle attr = open_numeric_attr(obj, name, Kind::real);
  double v = 0.0;
  check(H5Aread(attr, H5T_NATIVE_DOUBLE, &v), "cannot read attribute " + name);
  return v;
}

std::int64_t read_attr_int(hid_t obj, const std::string& name) {
  Handle attr = open_numeric_attr(obj, name, Kind::integer);
  std::int64_t v = 0;
  check(H5Aread(attr, H5T_NATIVE_INT64, &v), "cannot read attribute " + name);
  return v;
}

std::string read_attr_string(hid_t obj, const std::string& name) {
  Handle attr = open_attr(obj, name);
  Handle ftype(H5Aget_type(attr), H5Tclose);
  if (H5Tget_class(ftype) != H5T_STRING) throw Error("sample: attribute " + name + " is not a string");
  if (H5Tis_variable_str(ftype) > 0) {
    Handle mtype(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mtype, H5T_VARIABLE);
    H5Tset_cset(mtype, H5Tget_cset(ftype));
    char* p = nullptr;
    check(H5Aread(attr, mtype, &p), "cannot read attribute " + name);
    std::string s = p ? p : "";
    Handle space(H5Aget_space(attr), H5Sclose);
    H5Dvlen_reclaim(mtype, space, H5P_DEFAULT, &p);
    return s;
  }
  const std::size_t size = H5Tget_size(ftype);
  if (size == 0 || size > kMaxStringAttr) throw Error("sample: attribute " + name + " has a bad string size");
  std::string s(size, '\0');
  check(H5Aread(attr, ftype, s.data()), "cannot read attribute " + name);
  s.resize(std::strlen(s.c_str()));
  return s;
}

namespace {
std::vector<double> flat_vec3s(const std::vector<Vec3>& v) {
  std::vector<double> flat(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int a = 0; a < 3; ++a) flat[3 * i + a] = v[i][a];
  return flat;
}
std::array<double, 9> flat_mat3(const Mat3& m) {
  std::array<double, 9> flat;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) flat[3 * r + c] = m(r, c);
  return flat;
}
}  // namespace

void write_vec3s(hid_t parent, const std::string& name, const std::vector<Vec3>& v, const std::string& units,
                 Storage storage) {
  write_doubles(parent, name, flat_vec3s(v).data(), {v.size(), 3}, units, storage);
}
void write_vec3s(hid_t parent, const std::string& name, const std::vector<Vec3>& v) {
  write_doubles(parent, name, flat_vec3s(v).data(), {v.size(), 3});
}

std::vector<Vec3> read_vec3s(hid_t parent, const std::string& name, std::size_t n) {
  const auto flat = read_doubles(parent, name, {n, 3});
  std::vector<Vec3> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
  return v;
}

void write_mat3(hid_t parent, const std::string& name, const Mat3& m, const std::string& units) {
  write_doubles(parent, name, flat_mat3(m).data(), {3, 3}, units);
}
void write_mat3(hid_t parent, const std::string& name, const Mat3& m) {
  write_doubles(parent, name, flat_mat3(m).data(), {3, 3});
}

Mat3 read_mat3(hid_t parent, const std::string& name) {
  const auto flat = read_doubles(parent, name, {3, 3});
  Mat3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = flat[3 * r + c];
  return m;
}

}  // namespace qs::h5
