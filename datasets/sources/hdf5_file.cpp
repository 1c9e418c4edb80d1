#include "stablebc/sources/hdf5_file.h"

#include <fmt/format.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <type_traits>

#include "stablebc/common/error.h"

namespace stablebc::sources {

static_assert(std::is_same_v<hid_t, int64_t>, "HDF5 1.10+ identifiers are 64-bit");

namespace {

// HDF5 prints its error stack to stderr by default; the project reports its
// own one-line messages instead, with the innermost reason HDF5 gives.
void silence_hdf5() {
  static const bool silenced = [] {
    H5open();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)silenced;
}

herr_t keep_deepest(unsigned /*n*/, const H5E_error2_t* e, void* out) {
  auto& reason = *static_cast<std::string*>(out);
  if (e->desc && *e->desc) reason = e->desc;  // walked downward: the last one is the innermost
  return 0;
}

// HDF5's reason for the failure just seen, and a clear stack for the next.
std::string hdf5_reason() {
  std::string reason;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, keep_deepest, &reason);
  H5Eclear2(H5E_DEFAULT);
  return reason.empty() ? "HDF5 gave no reason" : reason;
}

H5Handle handle(hid_t id, herr_t (*close)(hid_t)) { return H5Handle(id, close); }

void check_fits(double count, size_t element_bytes, const std::string& where) {
  check_memory(count * static_cast<double>(element_bytes), where);
}

std::string clean(const std::string& path) {
  std::string p = path;
  while (!p.empty() && p.front() == '/') p.erase(p.begin());
  return p.empty() ? "/" : p;
}

}  // namespace

void check_memory(double bytes, const std::string& where) {
  const double memory = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (memory > 0 && bytes > memory / 2)
    throw InputError(fmt::format("{}: reading it would take {:.1f} GB, more than half of this machine's {:.1f} GB",
                                 where, bytes / 1e9, memory / 1e9));
}

std::string to_string(H5Kind kind) {
  switch (kind) {
    case H5Kind::kFloat: return "floating point";
    case H5Kind::kInteger: return "integer";
    case H5Kind::kBool: return "bool";
    case H5Kind::kString: return "string";
    case H5Kind::kCompound: return "compound";
    case H5Kind::kVariableLength: return "variable-length";
    case H5Kind::kOther: break;
  }
  return "unsupported";
}

H5Handle& H5Handle::operator=(H5Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
  }
  return *this;
}

void H5Handle::reset() {
  if (id_ >= 0 && close_) close_(id_);
  id_ = -1;
}

void H5File::fail(const std::string& object, const std::string& what) const {
  throw InputError(fmt::format("{}: {}: {} ({})", name_, clean(object), what, hdf5_reason()));
}

H5File H5File::open(const std::string& path) {
  silence_hdf5();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not an HDF5 file");
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 == 0) {
    H5Eclear2(H5E_DEFAULT);
    throw InputError(path + ": not an HDF5 file (no HDF5 signature)");
  }
  if (is_hdf5 < 0) throw InputError(fmt::format("{}: cannot be read as HDF5 ({})", path, hdf5_reason()));
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw InputError(fmt::format("{}: cannot open as HDF5 ({})", path, hdf5_reason()));
  return H5File(handle(id, H5Fclose), path);
}

H5File H5File::open_image(const std::string& bytes, const std::string& name) {
  silence_hdf5();
  H5Handle fapl = handle(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.valid() || H5Pset_fapl_core(fapl.get(), 64 * 1024, 0) < 0 ||
      H5Pset_file_image(fapl.get(), const_cast<char*>(bytes.data()), bytes.size()) < 0)
    throw InputError(fmt::format("{}: cannot be read as HDF5 ({})", name, hdf5_reason()));
  const hid_t id = H5Fopen(name.c_str(), H5F_ACC_RDONLY, fapl.get());
  if (id < 0) throw InputError(fmt::format("{}: cannot open as HDF5 ({})", name, hdf5_reason()));
  return H5File(handle(id, H5Fclose), name);
}

H5File H5File::create(const std::string& path) {
  silence_hdf5();
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) throw InputError(fmt::format("{}: cannot create ({})", path, hdf5_reason()));
  return H5File(handle(id, H5Fclose), path);
}

bool H5File::exists(const std::string& path) const {
  const std::string p = clean(path);
  if (p == "/") return true;
  std::string prefix;
  std::stringstream parts(p);
  for (std::string part; std::getline(parts, part, '/');) {
    if (part.empty()) continue;
    prefix += (prefix.empty() ? "" : "/") + part;
    const htri_t link = H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT);
    if (link <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    const htri_t object = H5Oexists_by_name(file_.get(), prefix.c_str(), H5P_DEFAULT);
    if (object <= 0) {  // a dangling soft link
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
  }
  return true;
}

H5Handle H5File::open_object(const std::string& path) const {
  if (!exists(path)) throw InputError(fmt::format("{}: no {}", name_, clean(path)));
  const hid_t id = H5Oopen(file_.get(), clean(path).c_str(), H5P_DEFAULT);
  if (id < 0) fail(path, "cannot open");
  return handle(id, H5Oclose);
}

bool H5File::is_group(const std::string& path) const {
  if (!exists(path)) return false;
  return H5Iget_type(open_object(path).get()) == H5I_GROUP;
}

bool H5File::is_dataset(const std::string& path) const {
  if (!exists(path)) return false;
  return H5Iget_type(open_object(path).get()) == H5I_DATASET;
}

namespace {
herr_t collect_name(hid_t /*group*/, const char* name, const H5L_info_t* /*info*/, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}
}  // namespace

std::vector<std::string> H5File::members(const std::string& path) const {
  if (!is_group(path)) throw InputError(fmt::format("{}: {} is not a group", name_, clean(path)));
  H5Handle group = handle(H5Gopen2(file_.get(), clean(path).c_str(), H5P_DEFAULT), H5Gclose);
  if (!group.valid()) fail(path, "cannot open the group");
  std::vector<std::string> names;
  if (H5Literate(group.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_name, &names) < 0)
    fail(path, "cannot list the group");
  std::sort(names.begin(), names.end());
  return names;
}

std::string H5File::listing(const std::string& path) const {
  std::vector<std::string> names;
  try {
    names = members(path);
  } catch (const InputError&) {
    return "nothing";
  }
  if (names.empty()) return "nothing";
  std::string out;
  const size_t shown = std::min<size_t>(names.size(), 12);
  for (size_t i = 0; i < shown; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > shown) out += fmt::format(" and {} more", names.size() - shown);
  return out;
}

H5Handle H5File::open_dataset(const std::string& path) const {
  if (!exists(path)) {
    const std::string p = clean(path);
    const auto slash = p.rfind('/');
    const std::string parent = slash == std::string::npos ? "/" : p.substr(0, slash);
    throw InputError(fmt::format("{}: no dataset {} ({} has {})", name_, p, parent, listing(parent)));
  }
  const hid_t id = H5Dopen2(file_.get(), clean(path).c_str(), H5P_DEFAULT);
  if (id < 0) {
    H5Eclear2(H5E_DEFAULT);
    throw InputError(fmt::format("{}: {} is a group, not a dataset (it has {})", name_, clean(path),
                                 listing(path)));
  }
  return handle(id, H5Dclose);
}

namespace {
H5Kind kind_of(hid_t type) {
  switch (H5Tget_class(type)) {
    case H5T_FLOAT: return H5Kind::kFloat;
    case H5T_INTEGER:
    case H5T_BITFIELD: return H5Kind::kInteger;
    case H5T_ENUM: return H5Tget_nmembers(type) == 2 ? H5Kind::kBool : H5Kind::kInteger;  // h5py's bool
    case H5T_STRING: return H5Kind::kString;
    case H5T_COMPOUND: return H5Kind::kCompound;
    case H5T_VLEN: return H5Kind::kVariableLength;
    default: return H5Kind::kOther;
  }
}
}  // namespace

H5Shape H5File::shape(const std::string& dataset) const {
  const H5Handle ds = open_dataset(dataset);
  const H5Handle space = handle(H5Dget_space(ds.get()), H5Sclose);
  const H5Handle type = handle(H5Dget_type(ds.get()), H5Tclose);
  if (!space.valid() || !type.valid()) fail(dataset, "cannot read its shape");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail(dataset, "cannot read its shape");
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
    fail(dataset, "cannot read its shape");
  H5Shape s;
  for (hsize_t d : dims) {
    if (d > static_cast<hsize_t>(std::numeric_limits<int64_t>::max() / 16))
      throw InputError(fmt::format("{}: {} declares an absurd size ({} in one dimension)", name_,
                                   clean(dataset), static_cast<unsigned long long>(d)));
    s.dims.push_back(static_cast<int64_t>(d));
  }
  s.kind = kind_of(type.get());
  s.element_size = H5Tget_size(type.get());
  return s;
}

void H5File::read_doubles_into(const std::string& dataset, int64_t row0, int64_t rows, int64_t col0, int64_t cols,
                               double* dst, int64_t dst_width, int64_t dst_col) const {
  const auto s = shape(dataset);
  const std::string where = name_ + ": " + clean(dataset);
  if (s.kind != H5Kind::kFloat)
    throw InputError(fmt::format("{} holds {} values; a state or action must be floating point", where,
                                 to_string(s.kind)));
  if (s.dims.empty() || s.dims.size() > 2)
    throw InputError(fmt::format("{} has rank {}; expected [rows] or [rows, columns]", where, s.dims.size()));
  const int64_t n_cols = s.dims.size() == 2 ? s.dims[1] : 1;
  if (row0 < 0 || rows < 0 || row0 + rows > s.dims[0] || col0 < 0 || cols < 0 || col0 + cols > n_cols ||
      dst_col < 0 || dst_col + cols > dst_width)
    throw InputError(fmt::format("{}: rows {}..{} and columns {}..{} are outside its [{}, {}]", where, row0,
                                 row0 + rows, col0, col0 + cols, s.dims[0], n_cols));
  if (rows == 0 || cols == 0) return;
  const H5Handle ds = open_dataset(dataset);
  const H5Handle file_space = handle(H5Dget_space(ds.get()), H5Sclose);
  const hsize_t start[2] = {static_cast<hsize_t>(row0), static_cast<hsize_t>(col0)};
  const hsize_t count[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)};
  if (H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0)
    fail(dataset, "cannot select the rows to read");
  // The destination's columns [dst_col, dst_col + cols) of its first `rows` rows.
  const hsize_t table[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(dst_width)};
  const hsize_t at[2] = {0, static_cast<hsize_t>(dst_col)};
  const hsize_t block[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)};
  const H5Handle memory = handle(H5Screate_simple(2, table, nullptr), H5Sclose);
  if (H5Sselect_hyperslab(memory.get(), H5S_SELECT_SET, at, nullptr, block, nullptr) < 0)
    fail(dataset, "cannot select where to read into");
  if (H5Dread(ds.get(), H5T_NATIVE_DOUBLE, memory.get(), file_space.get(), H5P_DEFAULT, dst) < 0)
    fail(dataset, "cannot read");
}

std::vector<int64_t> H5File::read_integers(const std::string& dataset) const {
  const auto s = shape(dataset);
  const std::string where = name_ + ": " + clean(dataset);
  if (s.dims.size() != 1) throw InputError(fmt::format("{} has rank {}; expected [rows]", where, s.dims.size()));
  if (s.kind != H5Kind::kInteger && s.kind != H5Kind::kBool && s.kind != H5Kind::kFloat)
    throw InputError(fmt::format("{} holds {} values; expected bool, integer or float flags", where,
                                 to_string(s.kind)));
  check_fits(static_cast<double>(s.dims[0]), 2 * sizeof(int64_t), where);
  std::vector<int64_t> out(static_cast<size_t>(s.dims[0]));
  if (out.empty()) return out;
  const H5Handle ds = open_dataset(dataset);
  if (s.kind == H5Kind::kBool) {  // an enum over a small integer: read its bytes as they are
    const H5Handle type = handle(H5Dget_type(ds.get()), H5Tclose);
    const H5Handle native = handle(H5Tget_native_type(type.get(), H5T_DIR_ASCEND), H5Tclose);
    const size_t size = H5Tget_size(native.get());
    if (size == 0 || size > 8) throw InputError(where + ": a bool of an unsupported size");
    std::vector<unsigned char> bytes(out.size() * size);
    if (H5Dread(ds.get(), native.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) < 0) fail(dataset, "cannot read");
    for (size_t i = 0; i < out.size(); ++i) {
      uint64_t v = 0;
      std::memcpy(&v, bytes.data() + i * size, size);
      out[i] = v != 0;
    }
    return out;
  }
  if (s.kind == H5Kind::kFloat) {
    std::vector<double> v(out.size());
    if (H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      fail(dataset, "cannot read");
    for (size_t i = 0; i < out.size(); ++i) out[i] = v[i] != 0.0;  // flags stored as 0.0 / 1.0
    return out;
  }
  if (H5Dread(ds.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) fail(dataset, "cannot read");
  return out;
}

std::vector<std::string> H5File::read_strings(const std::string& dataset) const {
  const auto s = shape(dataset);
  const std::string where = name_ + ": " + clean(dataset);
  if (s.kind != H5Kind::kString)
    throw InputError(fmt::format("{} holds {} values; expected strings", where, to_string(s.kind)));
  if (s.dims.size() != 1) throw InputError(fmt::format("{} has rank {}; expected [names]", where, s.dims.size()));
  const size_t n = static_cast<size_t>(s.dims[0]);
  check_fits(static_cast<double>(n), 64 + s.element_size, where);
  std::vector<std::string> out;
  if (n == 0) return out;
  const H5Handle ds = open_dataset(dataset);
  const H5Handle type = handle(H5Dget_type(ds.get()), H5Tclose);
  const H5Handle memory = handle(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_cset(memory.get(), H5Tget_cset(type.get()));  // h5py writes str as UTF-8: no conversion to ASCII
  if (H5Tis_variable_str(type.get()) > 0) {
    H5Tset_size(memory.get(), H5T_VARIABLE);
    std::vector<char*> text(n, nullptr);
    if (H5Dread(ds.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()) < 0) fail(dataset, "cannot read");
    for (char* t : text) out.emplace_back(t ? t : "");
    const H5Handle space = handle(H5Dget_space(ds.get()), H5Sclose);
    H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, text.data());
    return out;
  }
  const size_t size = s.element_size;
  H5Tset_size(memory.get(), size);
  std::vector<char> bytes(n * size);
  if (H5Dread(ds.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) < 0) fail(dataset, "cannot read");
  for (size_t i = 0; i < n; ++i) {
    const char* b = bytes.data() + i * size;
    out.emplace_back(b, strnlen(b, size));
  }
  return out;
}

bool H5File::has_attribute(const std::string& object, const std::string& name) const {
  if (!exists(object)) return false;
  const htri_t r = H5Aexists_by_name(file_.get(), clean(object).c_str(), name.c_str(), H5P_DEFAULT);
  if (r < 0) H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

H5Handle H5File::open_attribute(const std::string& object, const std::string& name, int type_class,
                                const char* one_what, H5Handle& type) const {
  const std::string where = fmt::format("attribute {} of {}", name, clean(object));
  H5Handle attr =
      handle(H5Aopen_by_name(file_.get(), clean(object).c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.valid()) fail(object, "no " + where);
  type = handle(H5Aget_type(attr.get()), H5Tclose);
  const H5Handle space = handle(H5Aget_space(attr.get()), H5Sclose);
  if (H5Tget_class(type.get()) != static_cast<H5T_class_t>(type_class) || H5Sget_simple_extent_npoints(space.get()) != 1)
    throw InputError(fmt::format("{}: {} is not {}", name_, where, one_what));
  return attr;
}

std::string H5File::string_attribute(const std::string& object, const std::string& name) const {
  H5Handle type;
  const H5Handle attr = open_attribute(object, name, H5T_STRING, "one string", type);
  const std::string reading = "cannot read attribute " + name;
  const H5Handle memory = handle(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_cset(memory.get(), H5Tget_cset(type.get()));  // h5py writes str as UTF-8: no conversion to ASCII
  if (H5Tis_variable_str(type.get()) > 0) {
    H5Tset_size(memory.get(), H5T_VARIABLE);
    char* text = nullptr;
    if (H5Aread(attr.get(), memory.get(), &text) < 0) fail(object, reading);
    std::string out = text ? text : "";
    H5free_memory(text);
    return out;
  }
  const size_t size = H5Tget_size(type.get());
  H5Tset_size(memory.get(), size);
  std::vector<char> bytes(size);
  if (H5Aread(attr.get(), memory.get(), bytes.data()) < 0) fail(object, reading);
  return std::string(bytes.data(), strnlen(bytes.data(), size));
}

int64_t H5File::integer_attribute(const std::string& object, const std::string& name) const {
  H5Handle type;
  const H5Handle attr = open_attribute(object, name, H5T_INTEGER, "one integer", type);
  int64_t v = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_INT64, &v) < 0) fail(object, "cannot read attribute " + name);
  return v;
}

// ---- writing -------------------------------------------------------------------

namespace {
H5Handle intermediate_groups() {
  H5Handle lcpl = handle(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return lcpl;
}
}  // namespace

void H5File::create_group(const std::string& path) const {
  const H5Handle lcpl = intermediate_groups();
  const H5Handle g = handle(H5Gcreate2(file_.get(), clean(path).c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
                            H5Gclose);
  if (!g.valid()) fail(path, "cannot create the group");
}

void H5File::write_doubles(const std::string& path, const double* data, int64_t rows, int64_t cols) const {
  const hsize_t dims[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)};
  const H5Handle space = handle(H5Screate_simple(cols > 0 ? 2 : 1, dims, nullptr), H5Sclose);
  const H5Handle lcpl = intermediate_groups();
  const H5Handle ds = handle(H5Dcreate2(file_.get(), clean(path).c_str(), H5T_IEEE_F64LE, space.get(), lcpl.get(),
                                        H5P_DEFAULT, H5P_DEFAULT),
                             H5Dclose);
  if (!ds.valid()) fail(path, "cannot create the dataset");
  if (rows > 0 && H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail(path, "cannot write");
}

void H5File::write_integers(const std::string& path, const std::vector<int64_t>& values) const {
  const hsize_t dims[1] = {values.size()};
  const H5Handle space = handle(H5Screate_simple(1, dims, nullptr), H5Sclose);
  const H5Handle lcpl = intermediate_groups();
  const H5Handle ds = handle(H5Dcreate2(file_.get(), clean(path).c_str(), H5T_STD_I64LE, space.get(), lcpl.get(),
                                        H5P_DEFAULT, H5P_DEFAULT),
                             H5Dclose);
  if (!ds.valid()) fail(path, "cannot create the dataset");
  if (!values.empty() && H5Dwrite(ds.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    fail(path, "cannot write");
}

void H5File::write_string_attribute(const std::string& object, const std::string& name,
                                    const std::string& value) const {
  const H5Handle type = handle(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);  // as h5py writes a str
  const H5Handle space = handle(H5Screate(H5S_SCALAR), H5Sclose);
  const H5Handle attr = handle(H5Acreate_by_name(file_.get(), clean(object).c_str(), name.c_str(), type.get(),
                                                 space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                               H5Aclose);
  const char* text = value.c_str();
  if (!attr.valid() || H5Awrite(attr.get(), type.get(), &text) < 0) fail(object, "cannot write attribute " + name);
}

void H5File::write_integer_attribute(const std::string& object, const std::string& name, int64_t value) const {
  const H5Handle space = handle(H5Screate(H5S_SCALAR), H5Sclose);
  const H5Handle attr = handle(H5Acreate_by_name(file_.get(), clean(object).c_str(), name.c_str(), H5T_STD_I64LE,
                                                 space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                               H5Aclose);
  if (!attr.valid() || H5Awrite(attr.get(), H5T_NATIVE_INT64, &value) < 0)
    fail(object, "cannot write attribute " + name);
}

void H5File::close() {
  if (!file_.valid()) return;
  const hid_t id = file_.release();
  const bool flushed = H5Fflush(id, H5F_SCOPE_GLOBAL) >= 0;
  const bool closed = H5Fclose(id) >= 0;
  if (!flushed || !closed) throw InputError(fmt::format("{}: cannot write ({})", name_, hdf5_reason()));
}

}  // namespace stablebc::sources
