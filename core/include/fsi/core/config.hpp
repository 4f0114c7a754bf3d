#pragma once
// Case files: one TOML file per scene, SI units, comments allowed, strictly validated.
//
// Every value a solver reads goes through ConfigTable, which checks type and physical range
// and, on failure, throws ConfigError with a message of the form
//   cases/dam_break.toml:12: fluid.density = -1000: expected a number > 0 [kg/m^3]
// (file, line, dotted key, offending value, what was expected). Values given on the command
// line as `--set fluid.density=998` replace file values before validation and are reported
// as `--set fluid.density=...` instead of file:line. Optional values with a default are
// recorded, so that resolved_toml() is the complete configuration that ran.
// After reading, check_all_keys_used() reports every key no reader asked for (typos).
//
// Paths: tables and keys are dotted ("fluid.density"); the entries of an array of tables
// count from 0 ("fluid.probe[1].x"). Numbers: a TOML integer is accepted where a number is
// expected; nan and inf never are; a float is accepted as an integer only if integral.
// Overrides "key=value": the key is such a path (an element index must exist; missing
// tables are created), the value is TOML ("tait" or tait, 1e-4, true, [0.0, -9.81]).

#include "fsi/core/error.hpp"
#include "fsi/core/types.hpp"

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace fsi::core {

// Admissible interval of a number read from a case file, with its unit for messages.
struct NumberRule {
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool min_exclusive = false;
    bool max_exclusive = false;
    std::string_view unit = "";
};
inline NumberRule positive(std::string_view unit = "") {
    return {0.0, NumberRule{}.max, true, false, unit};
}
inline NumberRule non_negative(std::string_view unit = "") {
    return {0.0, NumberRule{}.max, false, false, unit};
}
inline NumberRule any_number(std::string_view unit = "") {
    return {NumberRule{}.min, NumberRule{}.max, false, false, unit};
}
inline NumberRule in_range(double lo, double hi, std::string_view unit = "") {
    return {lo, hi, false, false, unit};
}

class CaseConfig;
struct ConfigState; // parsed document + bookkeeping, shared by all views

// A view of one table of the case file (the root, [fluid], [[probe]] entry, ...).
class ConfigTable {
  public:
    // Required values: a missing key, a wrong type or a value outside the rule throws.
    double number(std::string_view key, const NumberRule& rule) const;
    std::int64_t integer(std::string_view key, std::int64_t min, std::int64_t max) const;
    bool boolean(std::string_view key) const;
    std::string string(std::string_view key) const;
    // A string that must be one of `allowed` (message lists them).
    std::string choice(std::string_view key, std::initializer_list<std::string_view> allowed) const;
    // An array of kDim numbers, e.g. position = [0.1, 0.2].
    Vec vector(std::string_view key) const;
    // An array of numbers of any length (>= min_size), each checked against rule.
    std::vector<double> numbers(std::string_view key, const NumberRule& rule,
                                std::size_t min_size = 1) const;

    // Optional values: the fallback is used (and recorded in the resolved configuration)
    // when the key is absent; a present value is validated exactly like a required one.
    double number_or(std::string_view key, double fallback, const NumberRule& rule) const;
    std::int64_t integer_or(std::string_view key, std::int64_t fallback, std::int64_t min,
                            std::int64_t max) const;
    bool boolean_or(std::string_view key, bool fallback) const;
    std::string string_or(std::string_view key, std::string_view fallback) const;
    std::string choice_or(std::string_view key, std::string_view fallback,
                          std::initializer_list<std::string_view> allowed) const;
    Vec vector_or(std::string_view key, const Vec& fallback) const;

    bool has(std::string_view key) const;
    // Sub-tables: required, optional, and arrays of tables ([[probe]]).
    ConfigTable table(std::string_view key) const;
    std::optional<ConfigTable> optional_table(std::string_view key) const;
    std::vector<ConfigTable> tables(std::string_view key) const; // empty if absent
    std::vector<std::string> keys() const;

    // Dotted path of this table ("" for the root, "fluid", "probe[2]", ...).
    const std::string& path() const { return path_; }
    // Throw a ConfigError about `key` of this table, with file:line, for checks that involve
    // several values (e.g. "dx larger than the body"): fail("dx", "must be smaller than ...").
    [[noreturn]] void fail(std::string_view key, std::string_view what) const;

  private:
    friend class CaseConfig;
    ConfigTable(std::shared_ptr<ConfigState> state, std::string path, const void* node);
    std::shared_ptr<ConfigState> state_;
    std::string path_;
    const void* node_ = nullptr; // the toml table this view reads
};

class CaseConfig {
  public:
    // Parse a case file and apply overrides "dotted.key=value" (value in TOML syntax; a bare
    // word that is not valid TOML is taken as a string). A syntax error names file and line;
    // an override whose value does not parse names the override.
    static CaseConfig load(const std::filesystem::path& file,
                           std::span<const std::string> overrides = {});
    // Same, from text (tests). `name` stands for the file name in messages.
    static CaseConfig parse(std::string_view toml_text, std::string_view name,
                            std::span<const std::string> overrides = {});

    ConfigTable root() const;
    const std::filesystem::path& file() const;

    // Throw a ConfigError naming every key (file:line) that no reader has asked for. Top-level
    // tables listed in `ignored_tables` belong to another program and are skipped.
    void check_all_keys_used(std::initializer_list<std::string_view> ignored_tables = {}) const;

    // The configuration that ran: file values, overrides and recorded defaults, as TOML.
    std::string resolved_toml() const;

  private:
    explicit CaseConfig(std::shared_ptr<ConfigState> state);
    std::shared_ptr<ConfigState> state_;
};

// The [case] table every program reads (name, kind, description, t_end, output_interval,
// probe_interval: the case-file conventions of cases/README.md), validated the same way.
struct CaseHeader {
    std::string name;
    std::string kind;             // "fluid" | "solid" | "fsi"
    double t_end = 0.0;           // [s]
    double output_interval = 0.0; // [s]
    double probe_interval = 0.0;  // [s]
};
CaseHeader read_case_header(const ConfigTable& root);

// Command line shared by the three programs:
//   PROGRAM --case FILE [--output DIR] [--set key=value]... [--force] [--quiet]
//           [--coupler ENDPOINT]
struct RunOptions {
    std::filesystem::path case_file;
    std::filesystem::path output_dir; // default: output/<case file stem>
    std::vector<std::string> overrides;
    bool force = false;             // allow writing into an existing output directory
    bool quiet = false;             // no progress lines (CI, scripts)
    std::string coupler_endpoint;   // empty: standalone run
    std::filesystem::path keys_dir; // --keys: CURVE keys for a tcp:// coupler (empty: none)
    // Restart from the last complete checkpoint in this output directory (docs/coupling.md,
    // "Checkpoint and restart"); empty: a fresh run. The outputs continue in it: --output is
    // this directory (given or not).
    std::filesystem::path restart;
};

// Parse argv. Prints help and exits 0 for --help; throws ConfigError on bad arguments.
RunOptions parse_command_line(int argc, const char* const* argv, std::string_view program,
                              std::string_view description);

} // namespace fsi::core
