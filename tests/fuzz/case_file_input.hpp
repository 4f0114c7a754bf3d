#pragma once
// One input of the case-file fuzzer (fuzz_case_file.cpp) and of its regression test
// (tests/unit/core/test_fuzz_case_file_regressions.cpp): the text is read as a case file the
// way the programs read one, and every value in it through every reader of ConfigTable.
//
// Lines at the top of the form "#--set KEY=VALUE" (TOML comments) are applied as --set
// overrides, so the overrides' parser is fuzzed too. A refused input throws core::Error (a
// clear error); anything else that escapes is a bug (the fuzzer reports it as a crash).

#include "fsi/core/config.hpp"
#include "fsi/core/error.hpp"

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace fsi::fuzz {

enum class CaseFileOutcome { read, refused };

namespace detail {

// Every reader on every key, the errors they give counted as answers. Depth and count are
// bounded so that one input stays cheap.
inline void read_every_value(const core::ConfigTable& table, int depth, std::size_t& budget) {
    if (depth > 8) {
        return;
    }
    const auto attempt = [](auto&& read) {
        try {
            read();
        } catch (const core::ConfigError&) {
        }
    };
    for (const std::string& key : table.keys()) {
        if (budget == 0) {
            return;
        }
        --budget;
        // One reader per kind of value (a number, a string, an array, a table): each parses
        // what it can and refuses the rest; more readers per key cost more than they find
        // (the message of a refusal is the expensive part).
        attempt([&] { (void)table.number(key, core::positive("m")); });
        attempt([&] { (void)table.string(key); });
        attempt([&] { (void)table.vector(key); });
        attempt([&] {
            const core::ConfigTable sub = table.table(key);
            read_every_value(sub, depth + 1, budget);
        });
        attempt([&] {
            for (const core::ConfigTable& entry : table.tables(key)) {
                read_every_value(entry, depth + 1, budget);
            }
        });
    }
    attempt([&] { (void)table.number_or("fuzz_missing_key", 2.0, core::positive()); });
}

} // namespace detail

inline CaseFileOutcome read_case_file_input(std::string_view text) {
    std::vector<std::string> overrides;
    std::size_t line_start = 0;
    constexpr std::string_view marker = "#--set ";
    while (text.substr(line_start).starts_with(marker)) {
        const std::size_t end = text.find('\n', line_start);
        const std::size_t stop = end == std::string_view::npos ? text.size() : end;
        overrides.emplace_back(
            text.substr(line_start + marker.size(), stop - line_start - marker.size()));
        if (end == std::string_view::npos) {
            break;
        }
        line_start = end + 1;
    }
    try {
        const core::CaseConfig config = core::CaseConfig::parse(text, "fuzz.toml", overrides);
        const core::ConfigTable root = config.root();
        try {
            (void)core::read_case_header(root);
        } catch (const core::ConfigError&) {
        }
        std::size_t budget = 500;
        detail::read_every_value(root, 0, budget);
        (void)config.resolved_toml();
        config.check_all_keys_used();
        return CaseFileOutcome::read;
    } catch (const core::ConfigError&) {
        return CaseFileOutcome::refused;
    }
}

} // namespace fsi::fuzz
