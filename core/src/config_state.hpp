#pragma once
// The case-file reader's internal state and the helpers its two files share (config.cpp: the
// tables and the messages; config_overrides.cpp: --set). Not installed: private to fsi_core.

#include "fsi/core/config.hpp"

#include <toml.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace fsi::core {

// Tables are std::map so that pointers to values stay valid when defaults are inserted and
// the resolved output does not depend on hashing; the key order of the file is recovered
// from the source locations when writing.
using Value = toml::basic_value<toml::discard_comments, std::map, std::vector>;

struct ConfigState {
    std::string name; // the file as named in messages
    std::filesystem::path file;
    Value root;
    // Dotted path -> "--set key=value" for values and tables put in place by an override.
    std::map<std::string, std::string, std::less<>> set_by;
    std::set<std::string, std::less<>> used;     // paths some reader asked for
    std::set<std::string, std::less<>> defaults; // paths filled in from a reader's fallback
    // Line of the file value an override replaced, so that the resolved output keeps its place.
    std::map<const Value*, std::uint_least32_t> replaced_line;
};

namespace detail {

inline constexpr std::string_view kSetPrefix = "--set ";

std::string child_path(std::string_view parent, std::string_view key);
std::string element_path(std::string_view array_path, std::size_t index);
bool is_bare_key(std::string_view key);
// The value was read from the file (not put in place by --set or a default).
bool from_file(const ConfigState& state, const Value& value);
std::string type_name(const Value& value);
// "file:line" of a value (or of the table at `path`), or "--set key=value".
std::string origin(const ConfigState& state, std::string_view path, const Value* value);
// Applies one "--set dotted.key=value" to the document (config_overrides.cpp).
void apply_override(ConfigState& state, const std::string& override_text);

} // namespace detail

} // namespace fsi::core
