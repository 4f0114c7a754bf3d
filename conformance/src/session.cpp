#include "fsi/conformance/session.hpp"

#include <zmq.hpp>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace fsi::conformance {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// Poll slice [s]: bounds the reaction to the solid's exit.
constexpr double kSliceSeconds = 0.02;

std::atomic<int> g_sessions{0};

// The last lines of a log, for failure messages.
std::string tail(const std::string& text, std::size_t lines) {
    std::size_t pos = text.size();
    while (lines > 0 && pos > 0) {
        pos = text.rfind('\n', pos - 1);
        if (pos == std::string::npos) {
            return text;
        }
        --lines;
    }
    return text.substr(pos + 1);
}

} // namespace

std::string describe_status(int status) {
    std::ostringstream out;
    if (WIFEXITED(status)) {
        out << "exited with status " << WEXITSTATUS(status);
    } else if (WIFSIGNALED(status)) {
        out << "was killed by signal " << WTERMSIG(status);
    } else {
        out << "ended with wait status " << status;
    }
    return out.str();
}

bool exited_cleanly(int status) {
    return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

struct Session::Impl {
    zmq::context_t context{1};
    zmq::socket_t socket{context, zmq::socket_type::router};
    bool open = true;
    pid_t pid = -1;
    std::optional<int> status; // set once the solid has exited
    std::string identity;      // of the solid's DEALER (its first message)
    std::int64_t window = 0;   // last window sent, for heartbeats
    Clock::time_point last_sent = Clock::now();
    std::string endpoint;

    void start(const SolidCommand& command, const std::filesystem::path& output,
               const std::filesystem::path& log) {
        std::vector<std::string> args{command.solid.string(),
                                      "--case",
                                      command.case_file.string(),
                                      "--coupler",
                                      endpoint,
                                      "--output",
                                      output.string(),
                                      "--force",
                                      "--quiet"};
        for (const std::string& item : command.overrides) {
            args.push_back("--set");
            args.push_back(item);
        }
        std::vector<char*> argv;
        for (std::string& a : args) {
            argv.push_back(a.data());
        }
        argv.push_back(nullptr);
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd < 0) {
            throw CheckFailure("cannot write the log " + log.string() + ": " +
                               std::strerror(errno));
        }
        pid = fork();
        if (pid < 0) {
            ::close(fd);
            throw CheckFailure(std::string("cannot start the solid: fork: ") +
                               std::strerror(errno));
        }
        if (pid == 0) {
            dup2(fd, STDOUT_FILENO);
            dup2(fd, STDERR_FILENO);
            close_range(3, ~0U, 0);
            execv(argv[0], argv.data());
            const std::string what = std::string("fsi_conform: cannot execute ") + argv[0] + ": " +
                                     std::strerror(errno) + "\n";
            (void)!write(STDERR_FILENO, what.data(), what.size());
            _exit(127);
        }
        ::close(fd);
    }

    bool running() {
        if (status || pid <= 0) {
            return false;
        }
        int s = 0;
        const pid_t r = waitpid(pid, &s, WNOHANG);
        if (r == pid) {
            status = s;
            return false;
        }
        return true;
    }

    void kill_solid() {
        if (running()) {
            ::kill(pid, SIGKILL);
            int s = 0;
            if (waitpid(pid, &s, 0) == pid) {
                status = s;
            }
        }
    }

    // One message (identity, bytes) within `seconds`, or nothing.
    std::optional<std::string> poll_message(double seconds) {
        if (!open) {
            std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
            return std::nullopt;
        }
        zmq::pollitem_t items[] = {{static_cast<void*>(socket), 0, ZMQ_POLLIN, 0}};
        const auto ms =
            std::chrono::milliseconds(std::max<long>(0, static_cast<long>(seconds * 1e3)));
        try {
            zmq::poll(items, 1, ms);
        } catch (const zmq::error_t& error) {
            if (error.num() == EINTR) {
                return std::nullopt;
            }
            throw;
        }
        if ((items[0].revents & ZMQ_POLLIN) == 0) {
            return std::nullopt;
        }
        zmq::message_t from;
        zmq::message_t payload;
        if (!socket.recv(from, zmq::recv_flags::dontwait)) {
            return std::nullopt;
        }
        if (from.more()) {
            (void)socket.recv(payload, zmq::recv_flags::none);
            zmq::message_t rest;
            bool more = payload.more();
            while (more && socket.recv(rest, zmq::recv_flags::none)) {
                more = rest.more(); // extra frames are not part of the protocol
            }
        }
        if (identity.empty()) {
            identity = from.to_string();
        } else if (from.to_string() != identity) {
            return std::nullopt; // not the solid of this session
        }
        return payload.to_string();
    }

    void send_raw(const std::string& bytes) {
        if (identity.empty() || !open) {
            throw CheckFailure("internal: nothing to send to (no Hello yet)");
        }
        try {
            socket.send(zmq::buffer(identity), zmq::send_flags::sndmore);
            socket.send(zmq::buffer(bytes), zmq::send_flags::none);
        } catch (const zmq::error_t& error) {
            throw CheckFailure(std::string("cannot send to the solid (") + error.what() +
                               "): it has disconnected");
        }
        last_sent = Clock::now();
    }
};

Session::Session(const SolidCommand& command, const std::string& name)
    : impl_(std::make_unique<Impl>()) {
    const int n = ++g_sessions;
    log_file_ = command.work_dir / (name + ".log");
    output_dir_ = command.work_dir / ("output_" + name);
    std::ostringstream endpoint;
    endpoint << "ipc://" << command.endpoint_dir.string() << "/s" << n << ".ipc";
    impl_->endpoint = endpoint.str();
    // The solid first, so that it inherits none of the kit's sockets; it connects when the
    // kit binds (ZeroMQ retries the connection).
    impl_->start(command, output_dir_, log_file_);
    impl_->socket.set(zmq::sockopt::linger, 0);
    impl_->socket.set(zmq::sockopt::router_mandatory, 1);
    impl_->socket.bind(impl_->endpoint);
}

Session::~Session() {
    impl_->kill_solid();
}

std::string Session::receive_bytes(double seconds, const std::string& awaited) {
    const Clock::time_point started = Clock::now();
    for (;;) {
        if (!impl_->identity.empty() && impl_->open &&
            seconds_since(impl_->last_sent) >= heartbeat_interval) {
            try {
                send(impl_->window, coupling::Heartbeat{});
            } catch (const CheckFailure&) {
                // A gone solid is reported below, by its exit.
            }
        }
        const bool alive = impl_->running();
        if (auto bytes = impl_->poll_message(alive ? kSliceSeconds : 0.0)) {
            try {
                const coupling::Envelope envelope = coupling::decode(*bytes, "the solid");
                if (std::holds_alternative<coupling::Heartbeat>(envelope.body)) {
                    continue;
                }
                if (recording != nullptr) {
                    recording->push_back({'R', envelope.window, *bytes});
                }
            } catch (const coupling::CouplingError&) {
                // Returned as is: receive() reports it.
            }
            return *bytes;
        }
        if (!alive) {
            std::ostringstream what;
            what << "the solid " << describe_status(impl_->status.value_or(0))
                 << " while the kit awaited " << awaited << " (log " << log_file_.string()
                 << "; last lines: " << tail(log_text(), 3) << ")";
            throw CheckFailure(what.str());
        }
        if (seconds_since(started) > seconds) {
            std::ostringstream what;
            what << "no message from the solid for " << seconds << " s while the kit awaited "
                 << awaited << " (the solid was killed; log " << log_file_.string() << ")";
            impl_->kill_solid();
            throw CheckFailure(what.str());
        }
    }
}

coupling::Envelope Session::receive(double seconds, const std::string& awaited) {
    const std::string bytes = receive_bytes(seconds, awaited);
    try {
        return coupling::decode(bytes, "the solid");
    } catch (const coupling::CouplingError& error) {
        throw CheckFailure(std::string("while the kit awaited ") + awaited + ": " + error.what());
    }
}

void Session::send(std::int64_t window, coupling::Body body, std::uint32_t protocol_version) {
    impl_->window = window;
    const bool heartbeat = std::holds_alternative<coupling::Heartbeat>(body);
    const std::string bytes =
        coupling::encode(coupling::Envelope{protocol_version, window, 0, std::move(body)});
    impl_->send_raw(bytes);
    if (recording != nullptr && !heartbeat) {
        recording->push_back({'S', window, bytes});
    }
}

void Session::send_bytes(const std::string& bytes) {
    impl_->send_raw(bytes);
}

std::optional<int> Session::wait_exit(double seconds) {
    const Clock::time_point started = Clock::now();
    while (impl_->running()) {
        if (seconds_since(started) > seconds) {
            return std::nullopt;
        }
        (void)impl_->poll_message(kSliceSeconds); // drain what it still says
    }
    return impl_->status;
}

void Session::close_socket() {
    if (impl_->open) {
        impl_->socket.close();
        impl_->open = false;
    }
}

std::string Session::log_text() const {
    std::ifstream in(log_file_);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

} // namespace fsi::conformance
