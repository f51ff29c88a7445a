#include "evtol/record/timeseries.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fmt/format.h>
#include <stdexcept>
#include <utility>

#include "evtol/core/error.hpp"
#include "evtol/record/number_format.hpp"
#include "significant.hpp"

namespace evtol::record {

std::vector<std::string> timeseries_columns(std::size_t rotor_count) {
  std::vector<std::string> c = {"t",        "phase",     "x",          "y",
                                "z",        "vx",        "vy",         "vz",
                                "ax",       "ay",        "az",         "ax_body",
                                "ay_body",  "az_body",   "fx_body",    "fy_body",
                                "fz_body",  "roll",      "pitch",      "yaw",
                                "p",        "q",         "r",          "target_x",
                                "target_y", "target_z",  "Fx",         "Fy",
                                "Fz",       "thrust_total", "thrust_cmd_total"};
  for (std::size_t i = 1; i <= rotor_count; ++i) {
    c.push_back(fmt::format("omega_cmd_{}", i));
    c.push_back(fmt::format("omega_{}", i));
    c.push_back(fmt::format("thrust_{}", i));
    c.push_back(fmt::format("torque_{}", i));
  }
  return c;
}

namespace {
constexpr std::size_t kBufferBytes = 1 << 18;
constexpr std::size_t kMaxFieldChars = kMaxNumberChars + 1;  // number and separator

char* fields_any(char* p, const double* v, std::size_t count, int digits) {
  for (std::size_t i = 0; i < count; ++i) {
    *p++ = ',';
    p = write_significant(p, v[i], digits);
  }
  return p;
}

template <int... I>
constexpr std::array<detail::FieldsWriter, sizeof...(I)> scalar_writers(
    std::integer_sequence<int, I...>) {
  return {&detail::fields_scalar<I + 3>...};
}
/// Indexed by the digit count 3..kMaxFastDigits.
constexpr auto kScalarWriters =
    scalar_writers(std::make_integer_sequence<int, detail::kMaxFastDigits - 2>{});

/// The fastest writer of the digit count: AVX-512 or AVX2 batches where the CPU has them (3..9 digits),
/// else the inlined scalar path (3..12), else nullptr (fields_any).
detail::FieldsWriter pick_fields_writer(int digits) {
  if (auto* f = detail::avx512_fields_writer(digits)) return f;
  if (auto* f = detail::avx2_fields_writer(digits)) return f;
  return detail::scalar_fields_writer(digits);
}
}  // namespace

detail::FieldsWriter detail::scalar_fields_writer(int digits) {
  if (digits < 3 || digits > kMaxFastDigits) return nullptr;
  return kScalarWriters[static_cast<std::size_t>(digits - 3)];
}

CsvTimeSeriesWriter::CsvTimeSeriesWriter(std::filesystem::path path, std::size_t flush_every_rows,
                                         int significant_digits)
    : path_(std::move(path)),
      buf_(kBufferBytes),
      flush_every_(std::max<std::size_t>(1, flush_every_rows)),
      digits_(std::clamp(significant_digits, 3, 17)),
      fields_(pick_fields_writer(digits_)) {}

CsvTimeSeriesWriter::~CsvTimeSeriesWriter() {
  if (file_ != nullptr) {
    flush_buffer();
    std::fclose(file_);
  }
}

void CsvTimeSeriesWriter::begin(std::span<const std::string> columns) {
  file_ = std::fopen(path_.c_str(), "wb");
  if (file_ == nullptr) {
    throw RuntimeError(fmt::format("cannot write '{}': {}", path_.string(), std::strerror(errno)));
  }
  std::setvbuf(file_, nullptr, _IONBF, 0);  // our own buffer does the batching
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) header += ',';
    header += columns[i];
  }
  header += '\n';
  // Room for the widest row: every field at its maximum width.
  const std::size_t row_bytes = columns.size() * kMaxFieldChars + 64;
  if (buf_.size() < 4 * row_bytes) buf_.resize(4 * row_bytes);
  std::fwrite(header.data(), 1, header.size(), file_);
  std::fflush(file_);
}

void CsvTimeSeriesWriter::row(std::span<const double> values, std::string_view phase) {
  // + 64: the SIMD writers store whole 64-byte blocks past the last field.
  const std::size_t need = (values.size() + 1) * kMaxFieldChars + phase.size() + 8 + 64;
  if (used_ + need > buf_.size()) flush_buffer();
  char* p = buf_.data() + used_;
  if (!values.empty()) {
    p = write_significant(p, values[0], 17);  // t exactly
    *p++ = ',';
    std::memcpy(p, phase.data(), phase.size());
    p += phase.size();
  }
  if (values.size() > 1) {
    p = fields_ != nullptr ? fields_(p, values.data() + 1, values.size() - 1)
                           : fields_any(p, values.data() + 1, values.size() - 1, digits_);
  }
  *p++ = '\n';
  used_ = static_cast<std::size_t>(p - buf_.data());
  ++rows_;
  if (++since_flush_ >= flush_every_) flush_buffer();
}

void CsvTimeSeriesWriter::flush_buffer() {
  if (file_ == nullptr || used_ == 0) return;
  if (std::fwrite(buf_.data(), 1, used_, file_) != used_) {
    used_ = 0;
    throw RuntimeError(fmt::format("write to '{}' failed: {}", path_.string(), std::strerror(errno)));
  }
  used_ = 0;
  since_flush_ = 0;
}

void CsvTimeSeriesWriter::end() {
  if (file_ == nullptr) return;
  flush_buffer();
  std::fclose(file_);
  file_ = nullptr;
}

void MemoryTimeSeries::reserve(std::size_t rows) {
  for (auto& c : data_) c.reserve(rows);
  phases_.reserve(rows);
}

void MemoryTimeSeries::begin(std::span<const std::string> columns) {
  columns_.clear();
  for (const auto& c : columns) {
    if (c != "phase") columns_.push_back(c);
  }
  data_.assign(columns_.size(), {});
  phases_.clear();
}

void MemoryTimeSeries::row(std::span<const double> values, std::string_view phase) {
  for (std::size_t i = 0; i < data_.size() && i < values.size(); ++i) data_[i].push_back(values[i]);
  phases_.emplace_back(phase);
}

const std::vector<double>& MemoryTimeSeries::column(std::string_view name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i] == name) return data_[i];
  }
  throw std::out_of_range(fmt::format("time series has no column '{}'", name));
}

}  // namespace evtol::record
