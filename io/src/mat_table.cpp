#include "mat_table.hpp"

#include <matio.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "pzt/core/errors.hpp"

namespace pzt::detail {

namespace {

struct MatCloser {
  void operator()(mat_t* mat) const { Mat_Close(mat); }
};
struct VarFreer {
  void operator()(matvar_t* var) const { Mat_VarFree(var); }
};
using MatFile = std::unique_ptr<mat_t, MatCloser>;
using MatVar = std::unique_ptr<matvar_t, VarFreer>;

template <typename T>
std::vector<double> AsDoubles(const void* data, size_t count) {
  const T* values = static_cast<const T*>(data);
  return std::vector<double>(values, values + count);
}

// The elements of a real numeric variable as doubles; empty for any other kind.
std::vector<double> Elements(const matvar_t& var) {
  if (var.isComplex || var.isLogical || !var.data) return {};
  size_t count = 1;
  for (int d = 0; d < var.rank; ++d) count *= var.dims[d];
  switch (var.class_type) {
    case MAT_C_DOUBLE:
      return AsDoubles<double>(var.data, count);
    case MAT_C_SINGLE:
      return AsDoubles<float>(var.data, count);
    case MAT_C_INT8:
      return AsDoubles<std::int8_t>(var.data, count);
    case MAT_C_UINT8:
      return AsDoubles<std::uint8_t>(var.data, count);
    case MAT_C_INT16:
      return AsDoubles<std::int16_t>(var.data, count);
    case MAT_C_UINT16:
      return AsDoubles<std::uint16_t>(var.data, count);
    case MAT_C_INT32:
      return AsDoubles<std::int32_t>(var.data, count);
    case MAT_C_UINT32:
      return AsDoubles<std::uint32_t>(var.data, count);
    case MAT_C_INT64:
      return AsDoubles<std::int64_t>(var.data, count);
    case MAT_C_UINT64:
      return AsDoubles<std::uint64_t>(var.data, count);
    default:
      return {};
  }
}

struct Candidate {
  std::string name;
  size_t rows = 0, cols = 0;  // column-major, as MATLAB stores it
  std::vector<double> values;
};

}  // namespace

bool IsMatFile(const std::string& first_bytes) {
  return first_bytes.rfind("MATLAB ", 0) == 0 && first_bytes.find("MAT-file") < 116;
}

Table ReadMatTable(const std::string& path) {
  const MatFile mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat) throw InputError(path, 0, "", "is not a MAT-file libmatio can read");
  std::vector<Candidate> candidates;
  std::map<size_t, int> length_count;
  while (MatVar var{Mat_VarReadNext(mat.get())}) {
    if (var->rank != 2 || !var->name) continue;
    Candidate c{var->name, var->dims[0], var->dims[1], Elements(*var)};
    if (c.values.empty()) continue;
    // A row vector is a column too; a matrix is columns of its rows.
    if (c.rows == 1) std::swap(c.rows, c.cols);
    if (c.rows < 2) continue;  // scalars are settings, not samples
    ++length_count[c.rows];
    candidates.push_back(std::move(c));
  }
  if (candidates.empty()) throw InputError(path, 0, "", "holds no real numeric vector variables");
  size_t rows = 0;
  int most = 0;
  for (const auto& [length, count] : length_count)
    if (count > most || (count == most && length > rows)) rows = length, most = count;
  Table t;
  t.file = path;
  for (const Candidate& c : candidates) {
    if (c.rows != rows) continue;
    for (size_t k = 0; k < c.cols; ++k) {
      t.header.push_back(c.cols == 1 ? c.name : c.name + "_" + std::to_string(k + 1));
      t.columns.emplace_back(c.values.begin() + k * rows, c.values.begin() + (k + 1) * rows);
      for (size_t r = 0; r < rows; ++r)
        if (!std::isfinite(t.columns.back()[r]))
          throw InputError(path, static_cast<int>(r + 1), t.header.back(),
                           "value is NaN or infinite");
    }
  }
  for (size_t r = 0; r < rows; ++r) t.line_of_row.push_back(static_cast<int>(r + 1));
  return t;
}

}  // namespace pzt::detail
