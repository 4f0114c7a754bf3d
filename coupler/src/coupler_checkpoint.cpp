#include "fsi/coupler/coupler_checkpoint.hpp"

#include "fsi/core/checkpoint_file.hpp"
#include "fsi/core/error.hpp"
#include "fsi/core/output.hpp"

#include <fstream>
#include <iomanip>
#include <sstream>
#include <system_error>

namespace fsi::coupler {

namespace {

constexpr const char* kIndexName = "complete.toml";
constexpr const char* kCouplerPrefix = "coupler_window_";

// The value of `key = value` in the index (strings unquoted), or empty.
std::string index_value(const std::string& text, const std::string& key) {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind(key + " = ", 0) != 0) {
            continue;
        }
        std::string value = line.substr(key.size() + 3);
        if (value.size() >= 2 && value.front() == '"' && value.back() == '"') {
            value = value.substr(1, value.size() - 2);
        }
        return value;
    }
    return {};
}

template <class Archive>
void archive_state(Archive& a, const CouplerState& state, std::string& config) {
    a("coupler.window", state.window);
    a("coupler.windows_csv_bytes", state.windows_csv_bytes);
    a("coupler.config", config);
    state.summary.archive(a);
    state.energy.archive(a);
    state.residual.archive(a);
}

} // namespace

std::filesystem::path checkpoint_directory(const std::filesystem::path& coupler_output) {
    return coupler_output / "checkpoint";
}

std::filesystem::path coupler_checkpoint_file(const std::filesystem::path& coupler_output,
                                              std::int64_t window) {
    return checkpoint_directory(coupler_output) / (kCouplerPrefix + std::to_string(window) + ".h5");
}

void mark_checkpoint_complete(const std::filesystem::path& coupler_output,
                              const CheckpointIndex& index) {
    const std::filesystem::path directory = checkpoint_directory(coupler_output);
    std::ostringstream text;
    text << std::setprecision(17)
         << "# The last complete coordinated checkpoint of this run (docs/coupling.md,\n"
            "# \"Checkpoint and restart\"): ./fsi run CASE --restart <run output>\n"
         << "window = " << index.window << "\n"
         << "t = " << index.t << "\n"
         << "coupler = \"" << index.coupler << "\"\n"
         << "fluid = \"" << index.fluid << "\"\n"
         << "solid = \"" << index.solid << "\"\n";
    const std::filesystem::path file = directory / kIndexName;
    std::filesystem::path temporary = file;
    temporary += ".tmp";
    core::write_text_file(temporary, text.str());
    std::error_code ec;
    std::filesystem::rename(temporary, file, ec);
    if (ec) {
        throw core::Error("coupler: cannot rename '" + temporary.string() + "' to '" +
                          file.string() + "': " + ec.message());
    }
    const std::string keep = coupler_checkpoint_file(coupler_output, index.window).filename();
    for (const auto& entry : std::filesystem::directory_iterator(directory, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind(kCouplerPrefix, 0) == 0 && name != keep) {
            std::filesystem::remove(entry.path(), ec);
        }
    }
}

CheckpointIndex read_checkpoint_index(const std::filesystem::path& coupler_output) {
    const std::filesystem::path file = checkpoint_directory(coupler_output) / kIndexName;
    std::ifstream in(file, std::ios::binary);
    if (!in) {
        throw core::ConfigError(
            "no complete checkpoint to restart from: '" + file.string() +
            "' does not exist (the run wrote none: coupling.checkpoint_interval = 0, or it "
            "stopped before its first checkpoint was complete)");
    }
    std::ostringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    CheckpointIndex index;
    try {
        index.window = std::stoll(index_value(text, "window"));
        index.t = std::stod(index_value(text, "t"));
    } catch (const std::exception&) {
        throw core::ConfigError("checkpoint index '" + file.string() +
                                "' is unreadable (truncated or damaged): no window/t");
    }
    index.coupler = index_value(text, "coupler");
    index.fluid = index_value(text, "fluid");
    index.solid = index_value(text, "solid");
    if (index.window <= 0 || index.coupler.empty()) {
        throw core::ConfigError("checkpoint index '" + file.string() +
                                "' is unreadable (truncated or damaged)");
    }
    return index;
}

void write_coupler_checkpoint(const std::filesystem::path& coupler_output,
                              const CouplerState& state, const std::string& config,
                              CheckpointIndex index) {
    std::filesystem::create_directories(checkpoint_directory(coupler_output));
    const std::filesystem::path file = coupler_checkpoint_file(coupler_output, state.window);
    core::CheckpointWriter writer(file);
    std::string text = config;
    archive_state(writer, state, text);
    writer.commit();
    index.window = state.window;
    index.coupler = file.filename().string();
    mark_checkpoint_complete(coupler_output, index);
}

CheckpointIndex read_coupler_checkpoint(const std::filesystem::path& coupler_output,
                                        const CouplerState& state, const std::string& config,
                                        std::int64_t window_count) {
    const CheckpointIndex index = read_checkpoint_index(coupler_output);
    const std::filesystem::path file = checkpoint_directory(coupler_output) / index.coupler;
    core::CheckpointReader reader(file);
    std::string stored;
    reader("coupler.config", stored);
    core::check_checkpoint_config(file, stored, config);
    archive_state(reader, state, stored);
    if (state.window != index.window || state.window < 1 || state.window >= window_count) {
        throw core::ConfigError("checkpoint '" + file.string() + "' holds window " +
                                std::to_string(state.window) + ", its index says " +
                                std::to_string(index.window) + " (the run has " +
                                std::to_string(window_count) + " windows)");
    }
    return index;
}

} // namespace fsi::coupler
