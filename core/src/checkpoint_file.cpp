// Checkpoint files in HDF5 (C API); layout in fsi/core/checkpoint_file.hpp.

#include "fsi/core/checkpoint_file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

namespace fsi::core {

namespace {

hid_t memory_type(CheckpointType type) {
    switch (type) {
    case CheckpointType::f64:
        return H5T_NATIVE_DOUBLE;
    case CheckpointType::i64:
        return H5T_NATIVE_INT64;
    case CheckpointType::i32:
        return H5T_NATIVE_INT32;
    case CheckpointType::u64:
        return H5T_NATIVE_UINT64;
    case CheckpointType::u8:
        return H5T_NATIVE_UINT8;
    }
    return H5T_NATIVE_UINT8;
}

hid_t file_type(CheckpointType type) {
    switch (type) {
    case CheckpointType::f64:
        return H5T_IEEE_F64LE;
    case CheckpointType::i64:
        return H5T_STD_I64LE;
    case CheckpointType::i32:
        return H5T_STD_I32LE;
    case CheckpointType::u64:
        return H5T_STD_U64LE;
    case CheckpointType::u8:
        return H5T_STD_U8LE;
    }
    return H5T_STD_U8LE;
}

const char* type_name(CheckpointType type) {
    switch (type) {
    case CheckpointType::f64:
        return "float64";
    case CheckpointType::i64:
        return "int64";
    case CheckpointType::i32:
        return "int32";
    case CheckpointType::u64:
        return "uint64";
    case CheckpointType::u8:
        return "uint8";
    }
    return "?";
}

// Closes an HDF5 identifier on scope exit.
struct Closer {
    hid_t id;
    herr_t (*close)(hid_t);
    ~Closer() {
        if (id >= 0) {
            close(id);
        }
    }
};

hid_t file_access_list() {
    const hid_t access = H5Pcreate(H5P_FILE_ACCESS);
#if H5_VERSION_GE(1, 10, 7)
    H5Pset_file_locking(access, false, true);
#endif
    return access;
}

} // namespace

struct CheckpointWriter::Impl {
    hid_t file = H5I_INVALID_HID;
    std::filesystem::path temporary;
};

CheckpointWriter::CheckpointWriter(std::filesystem::path file)
    : impl_(std::make_unique<Impl>()), file_(std::move(file)) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    impl_->temporary = file_;
    impl_->temporary += ".tmp";
    const Closer access{file_access_list(), H5Pclose};
    impl_->file =
        H5Fcreate(impl_->temporary.string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.id);
    if (impl_->file < 0) {
        throw Error("checkpoint '" + impl_->temporary.string() +
                    "': cannot create the file (does the directory exist and is it writable?)");
    }
    const Closer space{H5Screate(H5S_SCALAR), H5Sclose};
    const Closer attribute{
        H5Acreate2(impl_->file, "format", H5T_STD_I32LE, space.id, H5P_DEFAULT, H5P_DEFAULT),
        H5Aclose};
    const int format = kCheckpointFormat;
    if (attribute.id < 0 || H5Awrite(attribute.id, H5T_NATIVE_INT, &format) < 0) {
        throw Error("checkpoint '" + impl_->temporary.string() + "': cannot write its format");
    }
}

CheckpointWriter::~CheckpointWriter() {
    if (impl_ && impl_->file >= 0) {
        H5Fclose(impl_->file);
        std::error_code ec;
        std::filesystem::remove(impl_->temporary, ec);
    }
}

void CheckpointWriter::write_raw(std::string_view name, CheckpointType type, const void* data,
                                 std::size_t rows, std::size_t columns) {
    const std::string key(name);
    const hsize_t dims[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(columns)};
    const Closer space{H5Screate_simple(columns == 0 ? 1 : 2, dims, nullptr), H5Sclose};
    const Closer dataset{H5Dcreate2(impl_->file, key.c_str(), file_type(type), space.id,
                                    H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                         H5Dclose};
    if (space.id < 0 || dataset.id < 0 ||
        (rows > 0 &&
         H5Dwrite(dataset.id, memory_type(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)) {
        throw Error("checkpoint '" + impl_->temporary.string() + "': cannot write '" + key +
                    "' (disk full?)");
    }
}

void CheckpointWriter::commit() {
    if (H5Fclose(impl_->file) < 0) {
        impl_->file = H5I_INVALID_HID;
        throw Error("checkpoint '" + impl_->temporary.string() + "': cannot close (disk full?)");
    }
    impl_->file = H5I_INVALID_HID;
    std::error_code ec;
    std::filesystem::rename(impl_->temporary, file_, ec);
    if (ec) {
        throw Error("checkpoint: cannot rename '" + impl_->temporary.string() + "' to '" +
                    file_.string() + "': " + ec.message());
    }
}

struct CheckpointReader::Impl {
    hid_t file = H5I_INVALID_HID;
};

CheckpointReader::CheckpointReader(std::filesystem::path file)
    : impl_(std::make_unique<Impl>()), file_(std::move(file)) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file_, ec)) {
        throw ConfigError("checkpoint '" + file_.string() + "' does not exist");
    }
    const Closer access{file_access_list(), H5Pclose};
    impl_->file = H5Fopen(file_.string().c_str(), H5F_ACC_RDONLY, access.id);
    int format = 0;
    if (impl_->file >= 0) {
        const Closer attribute{H5Aopen(impl_->file, "format", H5P_DEFAULT), H5Aclose};
        if (attribute.id < 0 || H5Aread(attribute.id, H5T_NATIVE_INT, &format) < 0) {
            format = 0;
        }
    }
    if (impl_->file < 0 || format != kCheckpointFormat) {
        throw ConfigError("checkpoint '" + file_.string() +
                          "' is unreadable (truncated, damaged or not a checkpoint of format " +
                          std::to_string(kCheckpointFormat) + ")");
    }
}

CheckpointReader::~CheckpointReader() {
    if (impl_ && impl_->file >= 0) {
        H5Fclose(impl_->file);
    }
}

bool CheckpointReader::has(std::string_view name) const {
    const std::string key(name);
    return H5Lexists(impl_->file, key.c_str(), H5P_DEFAULT) > 0;
}

std::size_t CheckpointReader::row_count(std::string_view name) const {
    const std::string key(name);
    const Closer dataset{H5Dopen2(impl_->file, key.c_str(), H5P_DEFAULT), H5Dclose};
    if (dataset.id < 0) {
        throw ConfigError("checkpoint '" + file_.string() + "' has no '" + key +
                          "' (truncated, or written by another version)");
    }
    const Closer space{H5Dget_space(dataset.id), H5Sclose};
    hsize_t dims[2] = {0, 0};
    if (space.id < 0 || H5Sget_simple_extent_dims(space.id, dims, nullptr) < 1) {
        throw ConfigError("checkpoint '" + file_.string() + "': cannot read the size of '" + key +
                          "'");
    }
    return static_cast<std::size_t>(dims[0]);
}

void CheckpointReader::read_raw(std::string_view name, CheckpointType type, void* data,
                                std::size_t rows, std::size_t columns, bool array) {
    const std::string key(name);
    const std::string where = "checkpoint '" + file_.string() + "', '" + key + "'";
    const Closer dataset{H5Dopen2(impl_->file, key.c_str(), H5P_DEFAULT), H5Dclose};
    if (dataset.id < 0) {
        throw ConfigError("checkpoint '" + file_.string() + "' has no '" + key +
                          "' (truncated, or written by another version)");
    }
    const Closer stored_type{H5Dget_type(dataset.id), H5Tclose};
    const Closer space{H5Dget_space(dataset.id), H5Sclose};
    hsize_t dims[2] = {0, 0};
    const int rank = space.id < 0 ? -1 : H5Sget_simple_extent_ndims(space.id);
    if (rank < 1 || rank > 2 || H5Sget_simple_extent_dims(space.id, dims, nullptr) < 0) {
        throw ConfigError(where + ": unreadable shape");
    }
    const std::size_t stored_columns = rank == 2 ? static_cast<std::size_t>(dims[1]) : 0;
    const bool same_type = H5Tequal(stored_type.id, file_type(type)) > 0;
    if (!same_type || static_cast<std::size_t>(dims[0]) != rows || stored_columns != columns) {
        std::ostringstream what;
        what << where << ": expected " << (array ? "an array of " : "") << rows;
        if (columns > 0) {
            what << " x " << columns;
        }
        what << " " << type_name(type) << ", found " << dims[0];
        if (rank == 2) {
            what << " x " << dims[1];
        }
        what << (same_type ? "" : " of another type") << " (a checkpoint of another case?)";
        throw ConfigError(what.str());
    }
    if (rows > 0 &&
        H5Dread(dataset.id, memory_type(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
        throw ConfigError(where + ": cannot read the data (truncated or damaged file)");
    }
}

namespace {

// The setting lines of a resolved configuration (comments and blank lines dropped: the
// header names the case file by the path it was given, which is no difference), each with the
// table it is in.
std::vector<std::pair<std::string, std::string>> setting_lines(const std::string& text) {
    std::vector<std::pair<std::string, std::string>> lines;
    std::istringstream in(text);
    std::string line;
    std::string table;
    while (std::getline(in, line)) {
        const auto first = line.find_first_not_of(" \t");
        if (first == std::string::npos || line[first] == '#') {
            continue;
        }
        if (line[first] == '[') {
            table = line.substr(first);
        }
        lines.emplace_back(line, table);
    }
    return lines;
}

} // namespace

std::string first_config_difference(const std::string& checkpointed, const std::string& current) {
    const auto a = setting_lines(checkpointed);
    const auto b = setting_lines(current);
    for (std::size_t k = 0; k < std::max(a.size(), b.size()); ++k) {
        const std::string line_a = k < a.size() ? a[k].first : "(nothing)";
        const std::string line_b = k < b.size() ? b[k].first : "(nothing)";
        if (line_a != line_b) {
            const std::string& table = k < a.size() ? a[k].second : b[k].second;
            return "'" + line_a + "' (checkpoint) vs '" + line_b + "' (this run)" +
                   (table.empty() ? "" : " in " + table);
        }
    }
    return {};
}

void check_checkpoint_config(const std::filesystem::path& file, const std::string& checkpointed,
                             const std::string& current) {
    const std::string difference = first_config_difference(checkpointed, current);
    if (!difference.empty()) {
        throw ConfigError("checkpoint '" + file.string() +
                          "' was written by a run of another configuration: " + difference +
                          "; restart with the case file and --set options of that run");
    }
}

} // namespace fsi::core
