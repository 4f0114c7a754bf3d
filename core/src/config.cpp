// Case-file reader: a toml11 document plus the bookkeeping that turns every bad value into a
// message naming file, line, dotted key, the value and what was expected (see config.hpp).

#include "fsi/core/config.hpp"

#include "config_state.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

namespace fsi::core {

namespace detail {

constexpr std::size_t kMaxShownValueLength = 60; // longer values are cut in messages

Value& value_of(const void* node) {
    return *static_cast<Value*>(const_cast<void*>(node));
}

std::string child_path(std::string_view parent, std::string_view key) {
    std::string path(parent);
    if (!path.empty()) {
        path += '.';
    }
    path += key;
    return path;
}

std::string element_path(std::string_view array_path, std::size_t index) {
    return std::string(array_path) + "[" + std::to_string(index) + "]";
}

// Shortest text that reads back to the same double.
std::string shortest(double x) {
    if (std::isnan(x)) {
        return "nan";
    }
    if (std::isinf(x)) {
        return x > 0 ? "inf" : "-inf";
    }
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
    return std::string(buffer, result.ptr);
}

// A TOML float literal: shortest round-trip digits, always with '.' or an exponent.
std::string float_literal(double x) {
    std::string text = shortest(x);
    if (std::isfinite(x) && text.find_first_of(".eE") == std::string::npos) {
        text += ".0";
    }
    return text;
}

bool is_bare_key(std::string_view key) {
    return !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
        return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
               c == '_' || c == '-';
    });
}

std::string key_literal(const std::string& key) {
    return is_bare_key(key) ? key : toml::format_key(key);
}

bool from_file(const ConfigState& state, const Value& value) {
    return value.location().file_name() == state.name;
}

// Entries of a table in the order of the file; values added by overrides or defaults last.
std::vector<std::pair<const std::string*, const Value*>> ordered_entries(const ConfigState& state,
                                                                         const Value& table) {
    std::vector<std::tuple<bool, std::uint_least32_t, const std::string*, const Value*>> sorted;
    for (const auto& [key, value] : table.as_table()) {
        bool added = !from_file(state, value);
        std::uint_least32_t line = added ? 0u : value.location().line();
        if (const auto it = state.replaced_line.find(&value); it != state.replaced_line.end()) {
            added = false;
            line = it->second;
        }
        sorted.emplace_back(added, line, &key, &value);
    }
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
        return std::tie(std::get<0>(a), std::get<1>(a), *std::get<2>(a)) <
               std::tie(std::get<0>(b), std::get<1>(b), *std::get<2>(b));
    });
    std::vector<std::pair<const std::string*, const Value*>> entries;
    entries.reserve(sorted.size());
    for (const auto& entry : sorted) {
        entries.emplace_back(std::get<2>(entry), std::get<3>(entry));
    }
    return entries;
}

bool is_array_of_tables(const Value& value) {
    return value.is_array() && !value.as_array().empty() &&
           std::all_of(value.as_array().begin(), value.as_array().end(),
                       [](const Value& element) { return element.is_table(); });
}

// One value as TOML text on a single line (inline arrays and tables).
std::string inline_text(const ConfigState& state, const Value& value) {
    switch (value.type()) {
    case toml::value_t::boolean:
        return value.as_boolean() ? "true" : "false";
    case toml::value_t::integer:
        return std::to_string(value.as_integer());
    case toml::value_t::floating:
        return float_literal(value.as_floating());
    case toml::value_t::array: {
        std::string text = "[";
        for (std::size_t i = 0; i < value.as_array().size(); ++i) {
            text += (i == 0 ? "" : ", ") + inline_text(state, value.as_array()[i]);
        }
        return text + "]";
    }
    case toml::value_t::table: {
        std::string text = "{";
        bool first = true;
        for (const auto& [key, element] : ordered_entries(state, value)) {
            text += (first ? "" : ", ") + key_literal(*key) + " = " + inline_text(state, *element);
            first = false;
        }
        return text + "}";
    }
    case toml::value_t::empty:
        return "";
    default: // strings and dates
        return toml::format(value);
    }
}

std::string shown(const ConfigState& state, const Value& value) {
    std::string text = inline_text(state, value);
    if (text.size() > kMaxShownValueLength) {
        text = text.substr(0, kMaxShownValueLength - 3) + "...";
    }
    return text;
}

std::string type_name(const Value& value) {
    switch (value.type()) {
    case toml::value_t::boolean:
        return "a boolean";
    case toml::value_t::integer:
        return "an integer";
    case toml::value_t::floating:
        return "a floating-point number";
    case toml::value_t::string:
        return "a string";
    case toml::value_t::array:
        return "an array";
    case toml::value_t::table:
        return "a table";
    case toml::value_t::offset_datetime:
    case toml::value_t::local_datetime:
    case toml::value_t::local_date:
    case toml::value_t::local_time:
        return "a date/time";
    default:
        return "nothing";
    }
}

// Where a value (or table) came from: "file:line", "--set key=value", or just "file".
std::string origin(const ConfigState& state, std::string_view path, const Value* value) {
    if (const auto it = state.set_by.find(path); it != state.set_by.end()) {
        return it->second;
    }
    if (path.empty() || value == nullptr) {
        return state.name;
    }
    const auto location = value->location();
    if (location.file_name() == state.name) {
        return state.name + ":" + std::to_string(location.line());
    }
    if (location.file_name().starts_with(kSetPrefix)) {
        return location.file_name();
    }
    return state.name;
}

std::string describe(const NumberRule& rule, bool finite = false) {
    std::string text = finite ? "a finite number" : "a number";
    const bool low = std::isfinite(rule.min);
    const bool high = std::isfinite(rule.max);
    if (low && high) {
        text += std::string(" in ") + (rule.min_exclusive ? "(" : "[") + shortest(rule.min) + ", " +
                shortest(rule.max) + (rule.max_exclusive ? ")" : "]");
    } else if (low) {
        text += (rule.min_exclusive ? " > " : " >= ") + shortest(rule.min);
    } else if (high) {
        text += (rule.max_exclusive ? " < " : " <= ") + shortest(rule.max);
    }
    if (!rule.unit.empty()) {
        text += " [" + std::string(rule.unit) + "]";
    }
    return text;
}

bool admits(const NumberRule& rule, double x) {
    const bool above = rule.min_exclusive ? x > rule.min : x >= rule.min;
    const bool below = rule.max_exclusive ? x < rule.max : x <= rule.max;
    return std::isfinite(x) && above && below;
}

std::string describe_integer(std::int64_t min, std::int64_t max) {
    constexpr auto lowest = std::numeric_limits<std::int64_t>::min();
    constexpr auto highest = std::numeric_limits<std::int64_t>::max();
    if (min != lowest && max != highest) {
        return "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    }
    if (min != lowest) {
        return "an integer >= " + std::to_string(min);
    }
    if (max != highest) {
        return "an integer <= " + std::to_string(max);
    }
    return "an integer";
}

std::string describe_choice(std::initializer_list<std::string_view> allowed) {
    std::string text = "one of ";
    bool first = true;
    for (const auto& option : allowed) {
        text += (first ? "\"" : ", \"") + std::string(option) + "\"";
        first = false;
    }
    return text;
}

// "<origin>: <path> = <value>: expected <expected>[, found <found>]"
[[noreturn]] void throw_bad_value(const ConfigState& state, std::string_view path,
                                  const Value& value, std::string_view expected,
                                  std::string_view found = "") {
    std::string message = origin(state, path, &value) + ": " + std::string(path) + " = " +
                          shown(state, value) + ": expected " + std::string(expected);
    if (!found.empty()) {
        message += ", found " + std::string(found);
    }
    throw ConfigError(message);
}

[[noreturn]] void throw_wrong_type(const ConfigState& state, std::string_view path,
                                   const Value& value, std::string_view expected) {
    throw_bad_value(state, path, value, expected, type_name(value));
}

double read_number(const ConfigState& state, std::string_view path, const Value& value,
                   const NumberRule& rule) {
    double x = 0.0;
    if (value.is_floating()) {
        x = value.as_floating();
    } else if (value.is_integer()) {
        x = static_cast<double>(value.as_integer());
    } else {
        throw_wrong_type(state, path, value, describe(rule));
    }
    if (!admits(rule, x)) {
        throw_bad_value(state, path, value, describe(rule, !std::isfinite(x)));
    }
    return x;
}

std::int64_t read_integer(const ConfigState& state, std::string_view path, const Value& value,
                          std::int64_t min, std::int64_t max) {
    // 2^63: doubles in [-2^63, 2^63) convert to int64 exactly when integral.
    constexpr double two_to_63 = 9223372036854775808.0;
    std::int64_t n = 0;
    if (value.is_integer()) {
        n = value.as_integer();
    } else if (value.is_floating()) {
        const double x = value.as_floating();
        if (!(std::isfinite(x) && std::floor(x) == x && x >= -two_to_63 && x < two_to_63)) {
            throw_bad_value(state, path, value, describe_integer(min, max),
                            "a number that is not an integer");
        }
        n = static_cast<std::int64_t>(x);
    } else {
        throw_wrong_type(state, path, value, describe_integer(min, max));
    }
    if (n < min || n > max) {
        throw_bad_value(state, path, value, describe_integer(min, max));
    }
    return n;
}

std::string read_string(const ConfigState& state, std::string_view path, const Value& value) {
    if (!value.is_string()) {
        throw_wrong_type(state, path, value, "a string (in quotes)");
    }
    return value.as_string().str;
}

std::string read_choice(const ConfigState& state, std::string_view path, const Value& value,
                        std::initializer_list<std::string_view> allowed) {
    if (!value.is_string()) {
        throw_wrong_type(state, path, value, describe_choice(allowed));
    }
    const std::string& text = value.as_string().str;
    if (std::find(allowed.begin(), allowed.end(), text) == allowed.end()) {
        throw_bad_value(state, path, value, describe_choice(allowed));
    }
    return text;
}

bool read_boolean(const ConfigState& state, std::string_view path, const Value& value) {
    if (!value.is_boolean()) {
        throw_wrong_type(state, path, value, "true or false");
    }
    return value.as_boolean();
}

Vec read_vector(const ConfigState& state, std::string_view path, const Value& value) {
    const std::string expected = "an array of " + std::to_string(kDim) + " finite numbers";
    if (!value.is_array()) {
        throw_wrong_type(state, path, value, expected);
    }
    const auto& array = value.as_array();
    if (array.size() != static_cast<std::size_t>(kDim)) {
        throw_bad_value(state, path, value, expected,
                        "an array of length " + std::to_string(array.size()));
    }
    Vec vector;
    for (int i = 0; i < kDim; ++i) {
        const Value& element = array[static_cast<std::size_t>(i)];
        if (element.is_floating() && std::isfinite(element.as_floating())) {
            vector[i] = element.as_floating();
        } else if (element.is_integer()) {
            vector[i] = static_cast<double>(element.as_integer());
        } else {
            throw_bad_value(state, path, value, expected,
                            element.is_floating()
                                ? shown(state, element) + " at index " + std::to_string(i)
                                : type_name(element) + " at index " + std::to_string(i));
        }
    }
    return vector;
}

// ---- resolved output -------------------------------------------------------------------

std::string annotation(const ConfigState& state, const std::string& path) {
    if (const auto it = state.set_by.find(path); it != state.set_by.end()) {
        std::string comment = "  # " + it->second;
        for (std::size_t at; (at = comment.find('\n')) != std::string::npos;) {
            comment.replace(at, 1, "\\n"); // a multi-line override must not end the comment
        }
        return comment;
    }
    if (state.defaults.contains(path)) {
        return "  # default";
    }
    return "";
}

void write_table(const ConfigState& state, const Value& table, const std::string& header,
                 const std::string& path, std::string& out) {
    const auto entries = ordered_entries(state, table);
    for (const auto& [key, value] : entries) {
        if (!value->is_table() && !is_array_of_tables(*value)) {
            out += key_literal(*key) + " = " + inline_text(state, *value) +
                   annotation(state, child_path(path, *key)) + "\n";
        }
    }
    for (const auto& [key, value] : entries) {
        const std::string sub_header =
            header.empty() ? key_literal(*key) : header + "." + key_literal(*key);
        const std::string sub_path = child_path(path, *key);
        if (value->is_table()) {
            out += "\n[" + sub_header + "]" + annotation(state, sub_path) + "\n";
            write_table(state, *value, sub_header, sub_path, out);
        } else if (is_array_of_tables(*value)) {
            const auto& array = value->as_array();
            for (std::size_t i = 0; i < array.size(); ++i) {
                out += "\n[[" + sub_header + "]]" + annotation(state, sub_path) + "\n";
                write_table(state, array[i], sub_header, element_path(sub_path, i), out);
            }
        }
    }
}

// ---- unused keys -----------------------------------------------------------------------

void collect_unused(const ConfigState& state, const Value& table, const std::string& path,
                    std::initializer_list<std::string_view> ignored,
                    std::vector<std::string>& lines) {
    for (const auto& [key, value] : ordered_entries(state, table)) {
        if (path.empty() && std::find(ignored.begin(), ignored.end(), *key) != ignored.end()) {
            continue;
        }
        const std::string key_path = child_path(path, *key);
        if (!state.used.contains(key_path)) {
            lines.push_back(origin(state, key_path, value) + ": " + key_path +
                            (value->is_table() ? ": unknown table" : ": unknown key") +
                            " (nothing reads it: misspelt, or in the wrong table?)");
        } else if (value->is_table()) {
            collect_unused(state, *value, key_path, {}, lines);
        } else if (is_array_of_tables(*value)) {
            const auto& array = value->as_array();
            for (std::size_t i = 0; i < array.size(); ++i) {
                collect_unused(state, array[i], element_path(key_path, i), {}, lines);
            }
        }
    }
}

// toml11's message without its "[error] toml::function: " prefix.
std::string tidy_toml_message(std::string message) {
    if (message.starts_with("[error] ")) {
        message.erase(0, 8);
    }
    if (message.starts_with("toml::")) {
        const auto colon = message.find(": ");
        if (colon != std::string::npos && colon < message.find('\n')) {
            message.erase(0, colon + 2);
        }
    }
    return message;
}

} // namespace detail

using namespace detail;

// ---- ConfigTable -----------------------------------------------------------------------

ConfigTable::ConfigTable(std::shared_ptr<ConfigState> state, std::string path, const void* node)
    : state_(std::move(state)), path_(std::move(path)), node_(node) {}

namespace {

// The value of `key` in the table, marked as used; nullptr if absent.
Value* find_entry(ConfigState& state, const void* node, const std::string& key_path,
                  std::string_view key) {
    auto& entries = value_of(node).as_table();
    const auto it = entries.find(std::string(key));
    if (it == entries.end()) {
        return nullptr;
    }
    state.used.insert(key_path);
    return &it->second;
}

[[noreturn]] void throw_missing(const ConfigState& state, const std::string& table_path,
                                const void* node, const std::string& key_path,
                                std::string_view what) {
    throw ConfigError(origin(state, table_path, &value_of(node)) + ": " + key_path +
                      ": required key is missing from " +
                      (table_path.empty() ? std::string("the top level") : "[" + table_path + "]") +
                      " (expected " + std::string(what) + ")");
}

void record_default(ConfigState& state, const void* node, const std::string& key_path,
                    std::string_view key, Value value) {
    value_of(node).as_table()[std::string(key)] = std::move(value);
    state.used.insert(key_path);
    state.defaults.insert(key_path);
}

} // namespace

double ConfigTable::number(std::string_view key, const NumberRule& rule) const {
    const std::string key_path = child_path(path_, key);
    const Value* value = find_entry(*state_, node_, key_path, key);
    if (value == nullptr) {
        throw_missing(*state_, path_, node_, key_path, describe(rule));
    }
    return read_number(*state_, key_path, *value, rule);
}

std::int64_t ConfigTable::integer(std::string_view key, std::int64_t min, std::int64_t max) const {
    const std::string key_path = child_path(path_, key);
    const Value* value = find_entry(*state_, node_, key_path, key);
    if (value == nullptr) {
        throw_missing(*state_, path_, node_, key_path, describe_integer(min, max));
    }
    return read_integer(*state_, key_path, *value, min, max);
}

bool ConfigTable::boolean(std::string_view key) const {
    const std::string key_path = child_path(path_, key);
    const Value* value = find_entry(*state_, node_, key_path, key);
    if (value == nullptr) {
        throw_missing(*state_, path_, node_, key_path, "true or false");
    }
    return read_boolean(*state_, key_path, *value);
}

std::string ConfigTable::string(std::string_view key) const {
    const std::string key_path = child_path(path_, key);
    const Value* value = find_entry(*state_, node_, key_path, key);
    if (value == nullptr) {
        throw_missing(*state_, path_, node_, key_path, "a string");
    }
    return read_string(*state_, key_path, *value);
}

std::string ConfigTable::choice(std::string_view key,
                                std::initializer_list<std::string_view> allowed) const {
    const std::string key_path = child_path(path_, key);
    const Value* value = find_entry(*state_, node_, key_path, key);
    if (value == nullptr) {
        throw_missing(*state_, path_, node_, key_path, describe_choice(allowed));
    }
    return read_choice(*state_, key_path, *value, allowed);
}

Vec ConfigTable::vector(std::string_view key) const {
    const std::string key_path = child_path(path_, key);
    const Value* value = find_entry(*state_, node_, key_path, key);
    if (value == nullptr) {
        throw_missing(*state_, path_, node_, key_path,
                      "an array of " + std::to_string(kDim) + " numbers");
    }
    return read_vector(*state_, key_path, *value);
}

std::vector<double> ConfigTable::numbers(std::string_view key, const NumberRule& rule,
                                         std::size_t min_size) const {
    const std::string key_path = child_path(path_, key);
    const std::string expected =
        "an array of at least " + std::to_string(min_size) + " numbers, each " + describe(rule);
    const Value* value = find_entry(*state_, node_, key_path, key);
    if (value == nullptr) {
        throw_missing(*state_, path_, node_, key_path, expected);
    }
    if (!value->is_array()) {
        throw_wrong_type(*state_, key_path, *value, expected);
    }
    const auto& array = value->as_array();
    if (array.size() < min_size) {
        throw_bad_value(*state_, key_path, *value, expected,
                        "an array of length " + std::to_string(array.size()));
    }
    std::vector<double> result;
    result.reserve(array.size());
    for (std::size_t i = 0; i < array.size(); ++i) {
        result.push_back(read_number(*state_, element_path(key_path, i), array[i], rule));
    }
    return result;
}

double ConfigTable::number_or(std::string_view key, double fallback, const NumberRule& rule) const {
    FSI_ASSERT(admits(rule, fallback));
    const std::string key_path = child_path(path_, key);
    if (const Value* value = find_entry(*state_, node_, key_path, key)) {
        return read_number(*state_, key_path, *value, rule);
    }
    record_default(*state_, node_, key_path, key, Value(fallback));
    return fallback;
}

std::int64_t ConfigTable::integer_or(std::string_view key, std::int64_t fallback, std::int64_t min,
                                     std::int64_t max) const {
    FSI_ASSERT(fallback >= min && fallback <= max);
    const std::string key_path = child_path(path_, key);
    if (const Value* value = find_entry(*state_, node_, key_path, key)) {
        return read_integer(*state_, key_path, *value, min, max);
    }
    record_default(*state_, node_, key_path, key, Value(fallback));
    return fallback;
}

bool ConfigTable::boolean_or(std::string_view key, bool fallback) const {
    const std::string key_path = child_path(path_, key);
    if (const Value* value = find_entry(*state_, node_, key_path, key)) {
        return read_boolean(*state_, key_path, *value);
    }
    record_default(*state_, node_, key_path, key, Value(fallback));
    return fallback;
}

std::string ConfigTable::string_or(std::string_view key, std::string_view fallback) const {
    const std::string key_path = child_path(path_, key);
    if (const Value* value = find_entry(*state_, node_, key_path, key)) {
        return read_string(*state_, key_path, *value);
    }
    record_default(*state_, node_, key_path, key, Value(std::string(fallback)));
    return std::string(fallback);
}

std::string ConfigTable::choice_or(std::string_view key, std::string_view fallback,
                                   std::initializer_list<std::string_view> allowed) const {
    FSI_ASSERT(std::find(allowed.begin(), allowed.end(), fallback) != allowed.end());
    const std::string key_path = child_path(path_, key);
    if (const Value* value = find_entry(*state_, node_, key_path, key)) {
        return read_choice(*state_, key_path, *value, allowed);
    }
    record_default(*state_, node_, key_path, key, Value(std::string(fallback)));
    return std::string(fallback);
}

Vec ConfigTable::vector_or(std::string_view key, const Vec& fallback) const {
    const std::string key_path = child_path(path_, key);
    if (const Value* value = find_entry(*state_, node_, key_path, key)) {
        return read_vector(*state_, key_path, *value);
    }
    Value::array_type array;
    for (int i = 0; i < kDim; ++i) {
        array.emplace_back(fallback[i]);
    }
    record_default(*state_, node_, key_path, key, Value(std::move(array)));
    return fallback;
}

bool ConfigTable::has(std::string_view key) const {
    return value_of(node_).as_table().count(std::string(key)) != 0;
}

ConfigTable ConfigTable::table(std::string_view key) const {
    const std::string key_path = child_path(path_, key);
    const Value* value = find_entry(*state_, node_, key_path, key);
    if (value == nullptr) {
        throw ConfigError(origin(*state_, path_, &value_of(node_)) + ": " + key_path +
                          ": required table [" + key_path + "] is missing");
    }
    if (!value->is_table()) {
        throw_wrong_type(*state_, key_path, *value, "a table");
    }
    return ConfigTable(state_, key_path, value);
}

std::optional<ConfigTable> ConfigTable::optional_table(std::string_view key) const {
    if (!has(key)) {
        return std::nullopt;
    }
    return table(key);
}

std::vector<ConfigTable> ConfigTable::tables(std::string_view key) const {
    const std::string key_path = child_path(path_, key);
    const Value* value = find_entry(*state_, node_, key_path, key);
    if (value == nullptr) {
        return {};
    }
    std::string header = key_path; // the [[...]] header, without element indices
    for (std::size_t open; (open = header.find('[')) != std::string::npos;) {
        header.erase(open, header.find(']', open) - open + 1);
    }
    const std::string expected = "an array of tables, written as [[" + header + "]] sections";
    if (!value->is_array()) {
        throw_wrong_type(*state_, key_path, *value, expected);
    }
    std::vector<ConfigTable> result;
    const auto& array = value->as_array();
    for (std::size_t i = 0; i < array.size(); ++i) {
        if (!array[i].is_table()) {
            throw_bad_value(*state_, key_path, *value, expected,
                            type_name(array[i]) + " at index " + std::to_string(i));
        }
        result.push_back(ConfigTable(state_, element_path(key_path, i), &array[i]));
    }
    return result;
}

std::vector<std::string> ConfigTable::keys() const {
    std::vector<std::string> result;
    for (const auto& entry : ordered_entries(*state_, value_of(node_))) {
        result.push_back(*entry.first);
    }
    return result;
}

void ConfigTable::fail(std::string_view key, std::string_view what) const {
    if (key.empty()) {
        throw ConfigError(origin(*state_, path_, &value_of(node_)) + ": " +
                          (path_.empty() ? std::string("(top level)") : path_) + ": " +
                          std::string(what));
    }
    const std::string key_path = child_path(path_, key);
    const auto& entries = value_of(node_).as_table();
    if (const auto it = entries.find(std::string(key)); it != entries.end()) {
        if (state_->defaults.contains(key_path)) { // no line of its own: name the table's
            throw ConfigError(origin(*state_, path_, &value_of(node_)) + ": " + key_path + " = " +
                              shown(*state_, it->second) + " (default): " + std::string(what));
        }
        throw ConfigError(origin(*state_, key_path, &it->second) + ": " + key_path + " = " +
                          shown(*state_, it->second) + ": " + std::string(what));
    }
    throw ConfigError(origin(*state_, path_, &value_of(node_)) + ": " + key_path + ": " +
                      std::string(what));
}

// ---- CaseConfig ------------------------------------------------------------------------

CaseConfig::CaseConfig(std::shared_ptr<ConfigState> state) : state_(std::move(state)) {}

CaseConfig CaseConfig::load(const std::filesystem::path& file,
                            std::span<const std::string> overrides) {
    const std::string name = file.string();
    std::error_code error;
    if (!std::filesystem::exists(file, error)) {
        throw ConfigError(name + ": case file not found");
    }
    if (std::filesystem::is_directory(file, error)) {
        throw ConfigError(name + ": is a directory, not a case file");
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) {
        throw ConfigError(name + ": cannot open the case file for reading");
    }
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) {
        throw ConfigError(name + ": error while reading the case file");
    }
    CaseConfig config = parse(text.str(), name, overrides);
    config.state_->file = file;
    return config;
}

CaseConfig CaseConfig::parse(std::string_view toml_text, std::string_view name,
                             std::span<const std::string> overrides) {
    auto state = std::make_shared<ConfigState>();
    state->name = std::string(name);
    state->file = std::filesystem::path(name);
    std::istringstream in{std::string(toml_text)};
    try {
        state->root = toml::parse<toml::discard_comments, std::map, std::vector>(in, state->name);
    } catch (const toml::exception& e) {
        throw ConfigError(state->name + ":" + std::to_string(e.location().line()) +
                          ": TOML syntax error: " + tidy_toml_message(e.what()));
    } catch (const std::exception& e) {
        throw ConfigError(state->name + ": TOML syntax error: " + std::string(e.what()));
    }
    for (const std::string& override_text : overrides) {
        apply_override(*state, override_text);
    }
    return CaseConfig(std::move(state));
}

ConfigTable CaseConfig::root() const {
    return ConfigTable(state_, "", &state_->root);
}

const std::filesystem::path& CaseConfig::file() const {
    return state_->file;
}

void CaseConfig::check_all_keys_used(std::initializer_list<std::string_view> ignored_tables) const {
    std::vector<std::string> lines;
    collect_unused(*state_, state_->root, "", ignored_tables, lines);
    if (lines.empty()) {
        return;
    }
    std::string message;
    for (const auto& line : lines) {
        message += (message.empty() ? "" : "\n") + line;
    }
    throw ConfigError(message);
}

std::string CaseConfig::resolved_toml() const {
    std::string out = "# Resolved configuration of " + state_->name +
                      ": file values, --set overrides and the defaults that were used.\n";
    write_table(*state_, state_->root, "", "", out);
    return out;
}

CaseHeader read_case_header(const ConfigTable& root) {
    const ConfigTable table = root.table("case");
    CaseHeader header;
    header.name = table.string("name");
    header.kind = table.choice("kind", {"fluid", "solid", "fsi"});
    (void)table.string_or("description", "");
    header.t_end = table.number("t_end", positive("s"));
    header.output_interval = table.number("output_interval", positive("s"));
    header.probe_interval = table.number("probe_interval", positive("s"));
    return header;
}

} // namespace fsi::core
