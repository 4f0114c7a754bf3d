#pragma once
// Checkpoint files of a run (docs/coupling.md, "Checkpoint and restart"): the whole state of a
// solver (or of the coupler) as named HDF5 datasets, one per member, so that a restarted run
// continues bit for bit.
//
// Layout: every value is a dataset under the root group, named by its dotted name ("fluid.x").
// Floating-point data is float64 (an Eigen vector or matrix of N entries per item: rows x N),
// integers keep their width and signedness, bool is uint8, a string is a 1-D uint8 dataset.
// The root attribute `format` = kCheckpointFormat.
//
// Writing goes to "<file>.tmp", which commit() closes and renames to <file>: a file with the
// final name is always complete. Reading checks every dataset's type and size and throws
// core::ConfigError naming the file and the dataset (a truncated or foreign file, a missing
// value), so that a restart from a bad checkpoint stops with exit code 2 before anything is
// overwritten.
//
// Both classes are "archives": archive("name", value) writes the value (CheckpointWriter) or
// reads it into `value` (CheckpointReader), so one function listing the members of a state
// serves both directions (e.g. FluidModel::archive_state).

#include "fsi/core/error.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace fsi::core {

inline constexpr int kCheckpointFormat = 1;

// Element types a checkpoint dataset can hold.
enum class CheckpointType : std::uint8_t { f64, i64, i32, u64, u8 };

namespace detail {
template <class T> constexpr CheckpointType checkpoint_type() {
    using U = std::conditional_t<std::is_enum_v<T>, std::underlying_type<T>, std::type_identity<T>>;
    using V = typename U::type;
    if constexpr (std::is_same_v<V, double>) {
        return CheckpointType::f64;
    } else if constexpr (std::is_same_v<V, bool> || (std::is_integral_v<V> && sizeof(V) == 1)) {
        return CheckpointType::u8;
    } else if constexpr (std::is_integral_v<V> && sizeof(V) == 4 && std::is_signed_v<V>) {
        return CheckpointType::i32;
    } else if constexpr (std::is_integral_v<V> && sizeof(V) == 8 && std::is_signed_v<V>) {
        return CheckpointType::i64;
    } else {
        static_assert(std::is_integral_v<V> && sizeof(V) == 8, "unsupported checkpoint type");
        return CheckpointType::u64;
    }
}

// An Eigen fixed-size matrix of doubles (Vec, Mat, Mat3)?
template <class T, class = void> struct IsDoubleMatrix : std::false_type {};
template <class T>
struct IsDoubleMatrix<T, std::void_t<typename T::Scalar, decltype(T::SizeAtCompileTime)>>
    : std::bool_constant<std::is_same_v<typename T::Scalar, double> && (T::SizeAtCompileTime > 0)> {
};
} // namespace detail

class CheckpointWriter {
  public:
    // Creates "<file>.tmp" (truncating); `file`'s directory must exist.
    explicit CheckpointWriter(std::filesystem::path file);
    ~CheckpointWriter(); // without commit(): the temporary file is removed
    CheckpointWriter(const CheckpointWriter&) = delete;
    CheckpointWriter& operator=(const CheckpointWriter&) = delete;

    // Close the file and rename it to its final name.
    void commit();
    const std::filesystem::path& file() const { return file_; }

    template <class T> void operator()(std::string_view name, const T& value) {
        if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) {
            write_raw(name, detail::checkpoint_type<T>(), &value, 1, 0);
        } else {
            write_value(name, value);
        }
    }

  private:
    template <class T> void write_value(std::string_view name, const std::vector<T>& values) {
        if constexpr (detail::IsDoubleMatrix<T>::value) {
            static_assert(sizeof(T) == sizeof(double) * T::SizeAtCompileTime);
            write_raw(name, CheckpointType::f64, values.data(), values.size(),
                      static_cast<std::size_t>(T::SizeAtCompileTime));
        } else {
            write_raw(name, detail::checkpoint_type<T>(), values.data(), values.size(), 0);
        }
    }
    template <class T> void write_value(std::string_view name, const T& value) {
        static_assert(detail::IsDoubleMatrix<T>::value, "unsupported checkpoint value");
        write_raw(name, CheckpointType::f64, value.data(), 1,
                  static_cast<std::size_t>(T::SizeAtCompileTime));
    }
    void write_value(std::string_view name, const std::string& text) {
        write_raw(name, CheckpointType::u8, text.data(), text.size(), 0);
    }
    // rows items of `columns` elements (columns == 0: a 1-D dataset of rows elements).
    void write_raw(std::string_view name, CheckpointType type, const void* data, std::size_t rows,
                   std::size_t columns);

    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::filesystem::path file_;
};

class CheckpointReader {
  public:
    // Opens `file`; throws ConfigError naming it if it is missing or not a readable checkpoint.
    explicit CheckpointReader(std::filesystem::path file);
    ~CheckpointReader();
    CheckpointReader(const CheckpointReader&) = delete;
    CheckpointReader& operator=(const CheckpointReader&) = delete;

    const std::filesystem::path& file() const { return file_; }
    bool has(std::string_view name) const;

    template <class T> void operator()(std::string_view name, T& value) {
        if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) {
            read_raw(name, detail::checkpoint_type<T>(), &value, 1, 0, false);
        } else {
            read_value(name, value);
        }
    }

  private:
    template <class T> void read_value(std::string_view name, std::vector<T>& values) {
        const std::size_t rows = row_count(name);
        values.resize(rows);
        if constexpr (detail::IsDoubleMatrix<T>::value) {
            read_raw(name, CheckpointType::f64, values.data(), rows,
                     static_cast<std::size_t>(T::SizeAtCompileTime), true);
        } else {
            read_raw(name, detail::checkpoint_type<T>(), values.data(), rows, 0, true);
        }
    }
    template <class T> void read_value(std::string_view name, T& value) {
        static_assert(detail::IsDoubleMatrix<T>::value, "unsupported checkpoint value");
        read_raw(name, CheckpointType::f64, value.data(), 1,
                 static_cast<std::size_t>(T::SizeAtCompileTime), false);
    }
    void read_value(std::string_view name, std::string& text) {
        text.resize(row_count(name));
        read_raw(name, CheckpointType::u8, text.data(), text.size(), 0, true);
    }
    std::size_t row_count(std::string_view name) const;
    void read_raw(std::string_view name, CheckpointType type, void* data, std::size_t rows,
                  std::size_t columns, bool array);

    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::filesystem::path file_;
};

// The first line where two resolved configurations differ, as "key = value" of each side
// (empty if equal): the message of a restart from a checkpoint of another case.
std::string first_config_difference(const std::string& checkpointed, const std::string& current);

// Throws ConfigError naming `file` and the first differing key if the configuration stored in
// a checkpoint is not the one of this run.
void check_checkpoint_config(const std::filesystem::path& file, const std::string& checkpointed,
                             const std::string& current);

} // namespace fsi::core
