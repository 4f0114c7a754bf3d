#pragma once
// One run of the solid under test: the kit binds a ZeroMQ ROUTER socket on a private ipc://
// endpoint, starts the solid (fork/exec, stdout and stderr into <log_dir>/<check>.log) with
//
//   SOLID --case CASE --coupler ENDPOINT --output DIR --force --quiet [--set k=v ...]
//
// and plays the coupler's (and, through the Welcome's ghost requirements, the fluid's) part.
// Every wait is bounded: a silent solid or one that exits while awaited throws CheckFailure
// naming what was awaited. The destructor kills the solid if it still runs.

#include "fsi/coupling/messages.hpp"

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fsi::conformance {

// A check failed; what() is the verdict's explanation (without the check's name).
class CheckFailure : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// One message of a recorded exchange (conformance/README.md "Record format"): sent to ('S')
// or received from ('R') the solid, its window, the raw fsi.v2 Envelope bytes.
struct RecordEntry {
    char direction = 'S';
    std::int64_t window = 0;
    std::string bytes;
};

struct SolidCommand {
    std::filesystem::path solid;        // executable under test
    std::filesystem::path case_file;    // the case it runs
    std::vector<std::string> overrides; // --set key=value, passed on
    std::filesystem::path work_dir;     // logs and output dirs go here
    std::filesystem::path endpoint_dir; // short directory for the ipc:// endpoints
};

class Session {
  public:
    // Binds a fresh endpoint and starts the solid; `name` names the log and output (e.g.
    // "translation").
    Session(const SolidCommand& command, const std::string& name);
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    // The next message of the solid other than a Heartbeat, within `seconds`; heartbeats are
    // sent to it every `heartbeat_interval` meanwhile (once it said Hello). Throws
    // CheckFailure "... while the kit awaited <awaited>" on silence, exit or a malformed message.
    coupling::Envelope receive(double seconds, const std::string& awaited);
    // The raw bytes of the next message, same rules (record/replay compares bytes).
    std::string receive_bytes(double seconds, const std::string& awaited);

    void send(std::int64_t window, coupling::Body body,
              std::uint32_t protocol_version = coupling::kProtocolVersion);
    void send_bytes(const std::string& bytes);

    // Wait up to `seconds` for the solid to exit; its exit status (as by waitpid) or nothing.
    std::optional<int> wait_exit(double seconds);
    // Close the socket: the kit vanishes (the solid must notice).
    void close_socket();

    std::string log_text() const;
    const std::filesystem::path& log_file() const { return log_file_; }
    const std::filesystem::path& output_dir() const { return output_dir_; }
    double heartbeat_interval = 0.5; // [s] the kit's heartbeat cadence towards the solid
    std::vector<RecordEntry>* recording = nullptr; // if set: every non-Heartbeat message

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::filesystem::path log_file_;
    std::filesystem::path output_dir_;
};

// "exited with status 3", "was killed by signal 9".
std::string describe_status(int status);
// The status means a clean exit 0.
bool exited_cleanly(int status);

} // namespace fsi::conformance
