// Run output helpers: output directory, text files, probe CSV (log lines: base/src/log.cpp).
// The HDF5/XDMF snapshot writer lives in snapshot_writer.cpp.

#include "fsi/core/output.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

namespace fsi::core {

namespace {

// Shortest decimal text that reads back to exactly the same double.
void append_double(std::string& out, double value) {
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    out.append(buffer, result.ptr);
}

} // namespace

void prepare_output_directory(const std::filesystem::path& dir, bool force) {
    std::error_code ec;
    if (std::filesystem::exists(dir, ec)) {
        if (!std::filesystem::is_directory(dir, ec)) {
            throw Error("output directory '" + dir.string() +
                        "' exists and is not a directory; choose another --output");
        }
        if (!force && !std::filesystem::is_empty(dir, ec)) {
            throw Error("output directory '" + dir.string() +
                        "' exists and is not empty; use --force to overwrite it or choose "
                        "another --output");
        }
        if (ec) {
            throw Error("cannot inspect output directory '" + dir.string() + "': " + ec.message());
        }
        return;
    }
    std::filesystem::create_directories(dir, ec);
    if (ec) {
        throw Error("cannot create output directory '" + dir.string() + "': " + ec.message());
    }
}

void write_text_file(const std::filesystem::path& file, const std::string& content) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (!out) {
        throw Error("cannot open '" + file.string() + "' for writing");
    }
    out << content;
    out.flush();
    if (!out) {
        throw Error("cannot write '" + file.string() + "' (disk full?)");
    }
}

ProbeWriter::ProbeWriter(const std::filesystem::path& file, std::vector<std::string> columns)
    : file_(file), columns_(std::move(columns)) {
    check_columns();
    out_.open(file_, std::ios::binary | std::ios::trunc);
    if (!out_) {
        throw Error("cannot open probe file '" + file_.string() + "' for writing");
    }
    const std::string text = header();
    out_ << text;
    out_.flush();
    if (!out_) {
        throw Error("cannot write probe file '" + file_.string() + "'");
    }
    size_ = text.size();
}

ProbeWriter::ProbeWriter(const std::filesystem::path& file, std::vector<std::string> columns,
                         std::uintmax_t keep_bytes)
    : file_(file), columns_(std::move(columns)) {
    check_columns();
    const std::string text = header();
    {
        std::ifstream in(file_, std::ios::binary);
        std::string first(text.size(), '\0');
        if (!in || !in.read(first.data(), static_cast<std::streamsize>(first.size())) ||
            first != text) {
            throw ConfigError("probe file '" + file_.string() +
                              "' is missing or its header is not that of this run: cannot "
                              "continue it from the checkpoint");
        }
    }
    if (keep_bytes < text.size()) {
        throw ConfigError("probe file '" + file_.string() + "': the checkpoint records " +
                          std::to_string(keep_bytes) + " bytes, less than its header");
    }
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(file_, ec);
    if (ec || size < keep_bytes) {
        throw ConfigError("probe file '" + file_.string() +
                          "' is shorter than at the checkpoint (" + std::to_string(keep_bytes) +
                          " bytes): not the output of that run");
    }
    // Cut back at the first row written, so that a restart that fails before it (the other
    // participant refuses its checkpoint) leaves the file as it was.
    size_ = keep_bytes;
    pending_truncate_ = true;
}

void ProbeWriter::check_columns() const {
    for (std::size_t i = 0; i < columns_.size(); ++i) {
        const std::string& name = columns_[i];
        if (name.empty() || name == "t" || name.find_first_of(",\"\n\r") != std::string::npos) {
            throw Error("probe file '" + file_.string() + "': invalid column name '" + name +
                        "' (must be non-empty, not 't', without commas, quotes or newlines)");
        }
        for (std::size_t j = 0; j < i; ++j) {
            if (columns_[j] == name) {
                throw Error("probe file '" + file_.string() + "': duplicate column '" + name +
                            "' (two probes with the same name?)");
            }
        }
    }
}

std::string ProbeWriter::header() const {
    std::string text = "t";
    for (const auto& name : columns_) {
        text += ',';
        text += name;
    }
    text += '\n';
    return text;
}

void truncate_output_file(const std::filesystem::path& file, std::uintmax_t keep_bytes) {
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(file, ec);
    if (ec || size < keep_bytes) {
        throw ConfigError("output file '" + file.string() + "' " +
                          (ec ? "is missing" : "has " + std::to_string(size) + " bytes") +
                          ", the checkpoint records " + std::to_string(keep_bytes) +
                          ": it is not the output of the checkpointed run");
    }
    std::filesystem::resize_file(file, keep_bytes, ec);
    if (ec) {
        throw Error("cannot truncate '" + file.string() + "': " + ec.message());
    }
}

void ProbeWriter::write(double time, std::span<const double> values) {
    if (values.size() != columns_.size()) {
        throw Error("probe file '" + file_.string() + "': row with " +
                    std::to_string(values.size()) + " values for " +
                    std::to_string(columns_.size()) + " columns (internal error)");
    }
    if (pending_truncate_) {
        pending_truncate_ = false;
        truncate_output_file(file_, size_);
        out_.open(file_, std::ios::binary | std::ios::app);
        if (!out_) {
            throw Error("cannot open probe file '" + file_.string() + "' for appending");
        }
    }
    std::string row;
    row.reserve(24 * (values.size() + 1));
    append_double(row, time);
    for (const double value : values) {
        row += ',';
        append_double(row, value);
    }
    row += '\n';
    out_ << row;
    out_.flush();
    size_ += row.size();
    if (!out_) {
        throw Error("cannot write probe file '" + file_.string() + "' (disk full?)");
    }
}

} // namespace fsi::core
