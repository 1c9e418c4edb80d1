#pragma once
/// \file
/// A small RAII wrapper of the HDF5 C API (Debian's libhdf5-dev), enough to
/// read the demonstration layouts (hdf5_layouts.h) and write robomimic files.
/// HDF5's own printing of errors to stderr is switched off; every failure is
/// an InputError naming the file, the object's path and HDF5's reason.
///
/// The C API rather than HDF5's C++ one: its failures are return codes that
/// this wrapper turns into the project's messages in one place (the C++ API
/// throws its own exception types and prints its error stack unless told
/// not to per call), and it is one library fewer to link.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace stablebc::sources {

/// Refuses a read of `bytes` above half of this machine's memory before
/// anything is allocated (an HDF5 dataset may declare any size): InputError
/// naming `where`.
void check_memory(double bytes, const std::string& where);

/// An HDF5 identifier that closes itself (file, group, dataset, dataspace,
/// type, attribute, property list). Move-only.
class H5Handle {
 public:
  using Closer = int (*)(int64_t);
  H5Handle() = default;
  H5Handle(int64_t id, Closer close) : id_(id), close_(close) {}
  ~H5Handle() { reset(); }
  H5Handle(H5Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  H5Handle& operator=(H5Handle&& o) noexcept;
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  int64_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset();
  /// The identifier, no longer closed by this handle.
  int64_t release() {
    const int64_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  int64_t id_ = -1;
  Closer close_ = nullptr;
};

/// What a stored array holds, as the loader distinguishes it.
enum class H5Kind { kFloat, kInteger, kBool, kString, kCompound, kVariableLength, kOther };
std::string to_string(H5Kind kind);

struct H5Shape {
  std::vector<int64_t> dims;  ///< [] for a scalar
  H5Kind kind = H5Kind::kOther;
  size_t element_size = 0;    ///< bytes per element in the file
};

/// An open HDF5 file (read-only, or created for writing).
class H5File {
 public:
  /// Opens `path` read-only; InputError if it is missing, not HDF5 or unreadable.
  static H5File open(const std::string& path);
  /// Opens an HDF5 file image held in memory (the fuzzer); `name` is used in messages.
  static H5File open_image(const std::string& bytes, const std::string& name);
  /// Creates (truncates) `path` for writing.
  static H5File create(const std::string& path);

  const std::string& name() const { return name_; }

  /// Whether `path` (relative to the root, "a/b/c") names an object.
  bool exists(const std::string& path) const;
  bool is_group(const std::string& path) const;
  bool is_dataset(const std::string& path) const;
  /// The members of group `path` ("" or "/" is the root), sorted by name.
  std::vector<std::string> members(const std::string& path) const;
  /// "a, b, c" (at most 12 shown): what a message lists as present.
  std::string listing(const std::string& path) const;

  H5Shape shape(const std::string& dataset) const;
  /// Rows [row0, row0 + rows) and columns [col0, col0 + cols) of a 1-D or 2-D
  /// float dataset, converted to double, read straight into `dst`, a
  /// row-major table of `dst_width` columns: its rows 0.. and columns
  /// [dst_col, dst_col + cols). Reads only that block.
  void read_doubles_into(const std::string& dataset, int64_t row0, int64_t rows, int64_t col0, int64_t cols,
                         double* dst, int64_t dst_width, int64_t dst_col) const;
  /// A 1-D integer, bool or float dataset as int64 (booleans 0/1): episode ends.
  std::vector<int64_t> read_integers(const std::string& dataset) const;
  /// A 1-D dataset of strings (fixed or variable length).
  std::vector<std::string> read_strings(const std::string& dataset) const;

  bool has_attribute(const std::string& object, const std::string& name) const;
  /// A string attribute (fixed or variable length).
  std::string string_attribute(const std::string& object, const std::string& name) const;
  /// An integer attribute (scalar or one element).
  int64_t integer_attribute(const std::string& object, const std::string& name) const;

  // ---- writing ----
  void create_group(const std::string& path) const;
  /// A [rows, cols] float64 dataset (cols == 0: a 1-D dataset of `rows`).
  void write_doubles(const std::string& path, const double* data, int64_t rows, int64_t cols) const;
  void write_integers(const std::string& path, const std::vector<int64_t>& values) const;
  void write_string_attribute(const std::string& object, const std::string& name, const std::string& value) const;
  void write_integer_attribute(const std::string& object, const std::string& name, int64_t value) const;
  /// Flushes and closes; InputError with HDF5's reason on failure (a full disk).
  void close();

 private:
  H5File(H5Handle file, std::string name) : file_(std::move(file)), name_(std::move(name)) {}
  [[noreturn]] void fail(const std::string& object, const std::string& what) const;
  H5Handle open_dataset(const std::string& path) const;
  /// Attribute `name` of `object`, which must hold one value of HDF5 type
  /// class `type_class` (`one_what`: "one string"); its type into `type`.
  H5Handle open_attribute(const std::string& object, const std::string& name, int type_class, const char* one_what,
                          H5Handle& type) const;
  H5Handle open_object(const std::string& path) const;

  H5Handle file_;
  std::string name_;
};

}  // namespace stablebc::sources
