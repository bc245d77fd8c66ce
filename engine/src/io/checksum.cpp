#include "quicksand/io/checksum.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <set>
#include <string>
#include <utility>

#include "quicksand/types.hpp"

namespace qs {

namespace {

// ---------------------------------------------------------------- SHA-256 (FIPS 180-4)

class Sha256 {
 public:
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    bytes_ += n;
    while (n > 0) {
      const std::size_t take = std::min(n, sizeof(block_) - fill_);
      std::memcpy(block_ + fill_, p, take);
      fill_ += take;
      p += take;
      n -= take;
      if (fill_ == sizeof(block_)) {
        compress(block_);
        fill_ = 0;
      }
    }
  }
  std::string hex() {
    const std::uint64_t bits = bytes_ * 8;
    const unsigned char one = 0x80, zero = 0;
    add(&one, 1);
    while (fill_ != 56) add(&zero, 1);
    unsigned char length[8];
    for (int k = 0; k < 8; ++k) length[k] = static_cast<unsigned char>(bits >> (56 - 8 * k));
    add(length, 8);
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (std::uint32_t word : h_)
      for (int k = 28; k >= 0; k -= 4) out += digits[(word >> k) & 0xf];
    return out;
  }

 private:
  static std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }
  void compress(const unsigned char* b) {
    static const std::uint32_t k[64] = {
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
        0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
        0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
        0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
        0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
        0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
        0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};
    std::uint32_t w[64];
    for (int t = 0; t < 16; ++t)
      w[t] = std::uint32_t(b[4 * t]) << 24 | std::uint32_t(b[4 * t + 1]) << 16 | std::uint32_t(b[4 * t + 2]) << 8 |
             std::uint32_t(b[4 * t + 3]);
    for (int t = 16; t < 64; ++t) {
      const std::uint32_t s0 = rotr(w[t - 15], 7) ^ rotr(w[t - 15], 18) ^ (w[t - 15] >> 3);
      const std::uint32_t s1 = rotr(w[t - 2], 17) ^ rotr(w[t - 2], 19) ^ (w[t - 2] >> 10);
      w[t] = w[t - 16] + s0 + w[t - 7] + s1;
    }
    std::uint32_t a = h_[0], bb = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6], h = h_[7];
    for (int t = 0; t < 64; ++t) {
      const std::uint32_t t1 = h + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & f) ^ (~e & g)) + k[t] + w[t];
      const std::uint32_t t2 = (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & bb) ^ (a & c) ^ (bb & c));
      h = g;
      g = f;
      f = e;
      e = d + t1;
      d = c;
      c = bb;
      bb = a;
      a = t1 + t2;
    }
    const std::uint32_t v[8] = {a, bb, c, d, e, f, g, h};
    for (int i = 0; i < 8; ++i) h_[i] += v[i];
  }
  std::array<std::uint32_t, 8> h_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                     0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  unsigned char block_[64] = {};
  std::size_t fill_ = 0;
  std::uint64_t bytes_ = 0;
};

// ---------------------------------------------------------------- the canonical stream

// Limits that keep a corrupt file from making the checksum allocate much:
// numbers are read in slabs of at most this many bytes, strings and
// attributes whole up to it.
constexpr std::size_t kSlabBytes = std::size_t(8) << 20;
constexpr hsize_t kMaxElements = hsize_t(1) << 34;
constexpr hsize_t kMaxChunkBytes = hsize_t(64) << 20;
constexpr int kMaxDepth = 64;

[[noreturn]] void fail(const std::string& what) { throw Error("checksum: " + what); }

class Stream {
 public:
  void byte(char c) { sha_.add(&c, 1); }
  void u64(std::uint64_t v) {
    unsigned char b[8];
    for (int k = 0; k < 8; ++k) b[k] = static_cast<unsigned char>(v >> (8 * k));
    sha_.add(b, 8);
  }
  void str(const std::string& s) {
    u64(s.size());
    sha_.add(s.data(), s.size());
  }
  void raw(const void* data, std::size_t n) { sha_.add(data, n); }
  std::string hex() { return sha_.hex(); }

 private:
  Sha256 sha_;
};

// How a type enters the stream: its tag ('i', 'u', 'f', 's'), its element
// size, and for numbers the little-endian type HDF5 converts the values to.
struct Encoding {
  char tag = 0;
  std::size_t size = 0;
  hid_t le = -1;  // (a predefined type: not closed)
};

Encoding encoding_of(hid_t type, const std::string& where) {
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  if (cls == H5T_STRING) return {'s', 0, -1};
  if (cls == H5T_INTEGER) {
    const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
    const hid_t s[] = {H5T_STD_I8LE, H5T_STD_I16LE, H5T_STD_I32LE, H5T_STD_I64LE};
    const hid_t u[] = {H5T_STD_U8LE, H5T_STD_U16LE, H5T_STD_U32LE, H5T_STD_U64LE};
    for (int k = 0; k < 4; ++k)
      if (size == (std::size_t(1) << k)) return {is_signed ? 'i' : 'u', size, is_signed ? s[k] : u[k]};
  }
  if (cls == H5T_FLOAT) {
    if (size == 4) return {'f', 4, H5T_IEEE_F32LE};
    if (size == 8) return {'f', 8, H5T_IEEE_F64LE};
  }
  fail(where + " has a type the checksum does not cover (only integers, IEEE floats and strings)");
}

std::vector<hsize_t> dims_of_space(hid_t space, const std::string& where, hsize_t& total) {
  if (space < 0) fail("cannot read the dataspace of " + where);
  const H5S_class_t cls = H5Sget_simple_extent_type(space);
  total = 0;
  if (cls == H5S_NULL) return {};
  if (cls != H5S_SIMPLE && cls != H5S_SCALAR) fail("bad dataspace for " + where);
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0 || rank > H5S_MAX_RANK) fail("bad dataspace for " + where);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space, dims.data(), nullptr) < 0) fail("bad dataspace for " + where);
  total = 1;
  for (hsize_t d : dims) {
    if (d != 0 && total > kMaxElements / d) fail(where + " has too many elements");
    total *= d;
  }
  return dims;
}

void shape(Stream& out, const std::vector<hsize_t>& dims) {
  out.u64(dims.size());
  for (hsize_t d : dims) out.u64(d);
}

// Strings, each as its length and bytes (fixed-length ones up to their first NUL).
template <class Read>
void strings(Stream& out, hid_t ftype, hsize_t total, const std::string& where, Read&& read) {
  if (H5Tis_variable_str(ftype) > 0) {
    if (total > kSlabBytes / sizeof(char*)) fail(where + " holds too many strings");
    h5::Handle mtype(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mtype, H5T_VARIABLE);
    H5Tset_cset(mtype, H5Tget_cset(ftype));
    std::vector<char*> p(total, nullptr);
    if (total > 0 && read(mtype.id(), p.data()) < 0) fail("cannot read " + where);
    for (char* s : p) out.str(s ? std::string(s) : std::string());
    for (char* s : p) H5free_memory(s);
    return;
  }
  const std::size_t size = H5Tget_size(ftype);
  if (size == 0 || total > kSlabBytes / size) fail(where + " holds too many string bytes");
  std::vector<char> buffer(total * size);
  if (total > 0 && read(ftype, buffer.data()) < 0) fail("cannot read " + where);
  for (hsize_t k = 0; k < total; ++k) {
    const char* s = buffer.data() + k * size;
    out.str(std::string(s, strnlen(s, size)));
  }
}

void attribute(Stream& out, hid_t obj, const std::string& path, const std::string& name) {
  const std::string where = "attribute " + name + " of " + path;
  h5::Handle attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
  if (attr.id() < 0) fail("cannot open " + where);
  h5::Handle ftype(H5Aget_type(attr), H5Tclose);
  if (ftype.id() < 0) fail("cannot read the type of " + where);
  hsize_t total = 0;
  const std::vector<hsize_t> dims = dims_of_space(h5::Handle(H5Aget_space(attr), H5Sclose), where, total);
  const Encoding enc = encoding_of(ftype, where);
  out.byte('A');
  out.str(name);
  out.byte(enc.tag);
  if (enc.tag == 's') {
    shape(out, dims);
    strings(out, ftype, total, where, [&](hid_t mtype, void* buf) { return H5Aread(attr, mtype, buf); });
    return;
  }
  if (total > kSlabBytes / enc.size) fail(where + " is too large");
  out.u64(enc.size);
  shape(out, dims);
  std::vector<unsigned char> buffer(total * enc.size);
  if (total > 0 && H5Aread(attr, enc.le, buffer.data()) < 0) fail("cannot read " + where);
  out.raw(buffer.data(), buffer.size());
}

struct AttrNames {
  std::vector<std::string> names;
};

herr_t collect_attr(hid_t, const char* name, const H5A_info_t*, void* data) {
  static_cast<AttrNames*>(data)->names.emplace_back(name);
  return 0;
}

void attributes(Stream& out, hid_t obj, const std::string& path) {
  AttrNames found;
  hsize_t at = 0;
  if (H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &at, collect_attr, &found) < 0)
    fail("cannot list the attributes of " + path);
  for (const std::string& name : found.names) {
    if (path == "/" && name == kChecksumAttribute) continue;
    attribute(out, obj, path, name);
  }
}

// The storage a dataset claims must exist in the file, and its chunks and
// filters be ones the readers accept, before any of it is read.
void check_storage(hid_t set, const std::string& where, hsize_t raw) {
  h5::Handle dcpl(H5Dget_create_plist(set), H5Pclose);
  if (dcpl.id() < 0) fail("cannot read the layout of " + where);
  const H5D_layout_t layout = H5Pget_layout(dcpl);
  if (layout != H5D_COMPACT && layout != H5D_CONTIGUOUS && layout != H5D_CHUNKED)
    fail(where + " has an unsupported storage layout");
  if (H5Pget_external_count(dcpl) != 0) fail(where + " keeps its data in an external file");
  const int nfilters = H5Pget_nfilters(dcpl);
  if (nfilters < 0) fail("cannot read the filters of " + where);
  for (int f = 0; f < nfilters; ++f) {
    unsigned flags = 0;
    std::size_t nvalues = 0;
    const H5Z_filter_t id =
        H5Pget_filter2(dcpl, static_cast<unsigned>(f), &flags, &nvalues, nullptr, 0, nullptr, nullptr);
    if (id != H5Z_FILTER_DEFLATE && id != H5Z_FILTER_SHUFFLE && id != H5Z_FILTER_FLETCHER32)
      fail(where + " uses an unsupported filter");
  }
  if (layout == H5D_CHUNKED) {
    const int rank = H5Pget_chunk(dcpl, 0, nullptr);
    if (rank < 1 || rank > H5S_MAX_RANK) fail(where + " has bad chunk dimensions");
    std::vector<hsize_t> chunk(static_cast<std::size_t>(rank));
    if (H5Pget_chunk(dcpl, rank, chunk.data()) != rank) fail(where + " has bad chunk dimensions");
    hsize_t bytes = 8;
    for (hsize_t c : chunk) {
      if (c == 0 || bytes > kMaxChunkBytes / c) fail(where + " has chunks that are too large");
      bytes *= c;
    }
  }
  const hsize_t stored = H5Dget_storage_size(set);
  hsize_t file_size = 0;
  h5::Handle file(H5Iget_file_id(set), H5Fclose);
  if (file.id() < 0 || H5Fget_filesize(file, &file_size) < 0) fail("cannot read the file size for " + where);
  if (stored > file_size) fail(where + " claims more storage than the whole file");
  const bool complete = nfilters == 0 ? stored >= raw : (raw == 0 || (stored > 0 && raw / 1100 <= stored));
  if (!complete) fail(where + " claims values the file does not store");
}

void dataset(Stream& out, hid_t set, const std::string& path) {
  const std::string where = "dataset " + path;
  h5::Handle ftype(H5Dget_type(set), H5Tclose);
  if (ftype.id() < 0) fail("cannot read the type of " + where);
  h5::Handle space(H5Dget_space(set), H5Sclose);
  hsize_t total = 0;
  const std::vector<hsize_t> dims = dims_of_space(space, where, total);
  const Encoding enc = encoding_of(ftype, where);
  check_storage(set, where, total * (enc.tag == 's' ? 1 : enc.size));
  out.byte('D');
  out.str(path);
  out.byte(enc.tag);
  if (enc.tag == 's') {
    shape(out, dims);
    strings(out, ftype, total, where,
            [&](hid_t mtype, void* buf) { return H5Dread(set, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf); });
    return;
  }
  out.u64(enc.size);
  shape(out, dims);
  if (total == 0) return;
  if (dims.empty()) {  // a scalar
    std::vector<unsigned char> buffer(enc.size);
    if (H5Dread(set, enc.le, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()) < 0) fail("cannot read " + where);
    out.raw(buffer.data(), buffer.size());
    return;
  }
  // Slabs of whole rows (the first dimension), each converted to little-endian.
  const hsize_t row = total / dims[0] * enc.size;
  if (row > kSlabBytes) fail(where + " has rows that are too large");
  const hsize_t rows_per_slab = std::max<hsize_t>(1, kSlabBytes / row);
  std::vector<unsigned char> buffer(static_cast<std::size_t>(std::min(dims[0], rows_per_slab) * row));
  for (hsize_t first = 0; first < dims[0]; first += rows_per_slab) {
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    start[0] = first;
    count[0] = std::min(rows_per_slab, dims[0] - first);
    h5::Handle file_space(H5Scopy(space), H5Sclose);
    h5::Handle mem_space(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose);
    if (file_space.id() < 0 || mem_space.id() < 0 ||
        H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0 ||
        H5Dread(set, enc.le, mem_space, file_space, H5P_DEFAULT, buffer.data()) < 0)
      fail("cannot read " + where);
    out.raw(buffer.data(), static_cast<std::size_t>(count[0] * row));
  }
}

struct Walk {
  Stream& out;
  std::set<std::pair<unsigned long, haddr_t>> seen;  // (file number, object address) reached so far
};

struct Members {
  std::vector<std::string> names;
};

herr_t collect_link(hid_t, const char* name, const H5L_info_t* info, void* data) {
  if (info->type != H5L_TYPE_HARD) return -1;  // (soft and external links: refused below)
  static_cast<Members*>(data)->names.emplace_back(name);
  return 0;
}

void object(Walk& w, hid_t obj, const std::string& path, int depth) {
  if (depth > kMaxDepth) fail(path + " is nested too deeply");
  H5O_info_t info;
  if (H5Oget_info2(obj, &info, H5O_INFO_BASIC) < 0) fail("cannot read object " + path);
  if (!w.seen.emplace(info.fileno, info.addr).second) fail(path + " is an object reached twice (a hard link)");
  if (info.type == H5O_TYPE_DATASET) {
    dataset(w.out, obj, path);
    attributes(w.out, obj, path);
    return;
  }
  if (info.type != H5O_TYPE_GROUP) fail(path + " is neither a group nor a dataset");
  w.out.byte('G');
  w.out.str(path);
  attributes(w.out, obj, path);
  Members members;
  hsize_t at = 0;
  if (H5Literate(obj, H5_INDEX_NAME, H5_ITER_INC, &at, collect_link, &members) < 0)
    fail("cannot list the members of " + path + " (or it holds a soft or external link)");
  for (const std::string& name : members.names) {
    const std::string child = (path == "/" ? "/" : path + "/") + name;
    h5::Handle o(H5Oopen(obj, name.c_str(), H5P_DEFAULT), H5Oclose);
    if (o.id() < 0) fail("cannot open " + child);
    object(w, o, child, depth + 1);
  }
}

}  // namespace

std::string file_checksum(hid_t file) {
  Stream out;
  Walk w{out, {}};
  h5::Handle root(H5Oopen(file, "/", H5P_DEFAULT), H5Oclose);
  if (root.id() < 0) fail("cannot open the root group");
  object(w, root, "/", 0);
  return "sha256:" + out.hex();
}

std::vector<unsigned char> sealed_bytes(const h5::MemoryFile& file) {
  h5::write_attr(file.id(), kChecksumAttribute, file_checksum(file.id()));
  return file.bytes();
}

ChecksumStatus verify_checksum(hid_t file) {
  if (!h5::has_attr(file, kChecksumAttribute)) return ChecksumStatus::absent;
  const std::string stored = h5::read_attr_string(file, kChecksumAttribute);
  const std::string actual = file_checksum(file);
  if (stored != actual)
    throw Error("checksum mismatch: its datasets or attributes are not what the engine wrote (the file was "
                "damaged or edited; stored " + stored.substr(0, 19) + "..., computed " + actual.substr(0, 19) +
                "...)");
  return ChecksumStatus::verified;
}

}  // namespace qs
