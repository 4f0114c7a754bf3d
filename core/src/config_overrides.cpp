// --set dotted.key=value: the overrides of a case file (config.hpp), applied to the document
// before any reader sees it, each remembered so that messages name the option.

#include "config_state.hpp"

#include <charconv>
#include <optional>

namespace fsi::core::detail {

namespace {

// ---- overrides -------------------------------------------------------------------------

struct KeySegment {
    std::string name;
    std::optional<std::size_t> index; // name[index] addresses an element of an array of tables
};

// "fluid.probe[1].x" -> {fluid}, {probe, 1}, {x}; nullopt if malformed.
std::optional<std::vector<KeySegment>> split_key(std::string_view key) {
    std::vector<KeySegment> segments;
    std::size_t start = 0;
    while (true) {
        const std::size_t dot = key.find('.', start);
        std::string_view part =
            key.substr(start, dot == std::string_view::npos ? dot : dot - start);
        KeySegment segment;
        if (const std::size_t open = part.find('['); open != std::string_view::npos) {
            if (part.back() != ']' || open + 2 > part.size() - 1) {
                return std::nullopt;
            }
            const std::string_view digits = part.substr(open + 1, part.size() - open - 2);
            std::size_t index = 0;
            const auto result =
                std::from_chars(digits.data(), digits.data() + digits.size(), index);
            if (result.ec != std::errc() || result.ptr != digits.data() + digits.size()) {
                return std::nullopt;
            }
            segment.index = index;
            part = part.substr(0, open);
        }
        if (!is_bare_key(part)) {
            return std::nullopt;
        }
        segment.name = std::string(part);
        segments.push_back(std::move(segment));
        if (dot == std::string_view::npos) {
            return segments;
        }
        start = dot + 1;
    }
}

std::string_view trim(std::string_view text) {
    const auto first = text.find_first_not_of(" \t");
    if (first == std::string_view::npos) {
        return {};
    }
    const auto last = text.find_last_not_of(" \t");
    return text.substr(first, last - first + 1);
}

// The value of an override in TOML syntax; a bare word that is not TOML is a string.
Value parse_override_value(std::string_view text, const std::string& source) {
    std::istringstream in("value = " + std::string(text) + "\n");
    try {
        Value document = toml::parse<toml::discard_comments, std::map, std::vector>(in, source);
        if (document.as_table().size() == 1 && document.as_table().count("value") == 1) {
            return document.as_table().at("value");
        }
    } catch (const std::exception&) {
        // handled below
    }
    if (text.find_first_of("\"'[]{}=\n") != std::string_view::npos) {
        throw ConfigError(source + ": the value '" + std::string(text) +
                          "' is not valid TOML (strings in quotes, arrays like [1.0, 2.0])");
    }
    return Value(std::string(text));
}

} // namespace

void apply_override(ConfigState& state, const std::string& override_text) {
    const std::string source = std::string(kSetPrefix) + override_text;
    const std::size_t equals = override_text.find('=');
    if (equals == std::string::npos) {
        throw ConfigError(source + ": expected key=value, e.g. --set fluid.density=998");
    }
    const std::string_view key = trim(std::string_view(override_text).substr(0, equals));
    const std::string_view value_text = trim(std::string_view(override_text).substr(equals + 1));
    if (key.empty()) {
        throw ConfigError(source + ": the key is empty; expected key=value, e.g. "
                                   "--set fluid.density=998");
    }
    if (value_text.empty()) {
        throw ConfigError(source + ": the value is empty; write a string as \"\" if meant");
    }
    const auto segments = split_key(key);
    if (!segments) {
        throw ConfigError(source + ": '" + std::string(key) +
                          "' is not a dotted key like fluid.density or fluid.probe[0].x");
    }
    Value value = parse_override_value(value_text, source);

    Value* table = &state.root;
    std::string path;
    for (std::size_t s = 0; s < segments->size(); ++s) {
        const KeySegment& segment = (*segments)[s];
        const bool last = s + 1 == segments->size();
        auto& entries = table->as_table();
        const std::string name_path = child_path(path, segment.name);
        auto found = entries.find(segment.name);
        if (!segment.index && last) {
            if (found != entries.end() && from_file(state, found->second)) {
                state.replaced_line[&found->second] = found->second.location().line();
            }
            entries[segment.name] = std::move(value);
            state.set_by[name_path] = source;
            return;
        }
        if (found == entries.end()) {
            if (segment.index) {
                throw ConfigError(source + ": there is no array of tables " + name_path);
            }
            table = &(entries[segment.name] = Value(Value::table_type{}));
            path = name_path;
            state.set_by[path] = source;
            continue;
        }
        Value* next = &found->second;
        path = name_path;
        if (segment.index) {
            if (!next->is_array() || *segment.index >= next->as_array().size()) {
                throw ConfigError(source + ": " + name_path + " has no element [" +
                                  std::to_string(*segment.index) + "] (" +
                                  origin(state, name_path, next) + " is " + type_name(*next) +
                                  (next->is_array()
                                       ? " of length " + std::to_string(next->as_array().size())
                                       : "") +
                                  "; elements count from 0)");
            }
            next = &next->as_array()[*segment.index];
            path = element_path(name_path, *segment.index);
            if (last) {
                if (from_file(state, *next)) {
                    state.replaced_line[next] = next->location().line();
                }
                *next = std::move(value);
                state.set_by[path] = source;
                return;
            }
        }
        if (!next->is_table()) {
            throw ConfigError(source + ": " + path + " is not a table (" +
                              origin(state, path, next) + ": " + path + " is " + type_name(*next) +
                              ")");
        }
        table = next;
    }
}

} // namespace fsi::core::detail
