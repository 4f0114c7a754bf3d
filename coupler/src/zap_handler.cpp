#include "fsi/coupler/zap_handler.hpp"

#include "fsi/core/log.hpp"

#include <array>
#include <chrono>
#include <vector>

namespace fsi::coupler {
namespace {

// Z85 text of a 32-byte binary key (as a ZAP request carries it).
std::string z85(const zmq::message_t& key) {
    if (key.size() != 32) {
        return "(not a 32-byte key)";
    }
    std::array<char, 41> text{};
    zmq_z85_encode(text.data(), static_cast<const std::uint8_t*>(key.data()), key.size());
    return text.data();
}

} // namespace

ZapHandler::ZapHandler(zmq::context_t& context, std::map<std::string, std::string> keys)
    : socket_(context, zmq::socket_type::rep), keys_(std::move(keys)) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.bind("inproc://zeromq.zap.01");
    thread_ = std::thread([this] { serve(); });
}

ZapHandler::~ZapHandler() {
    stop_ = true;
    thread_.join();
}

void ZapHandler::serve() {
    while (!stop_) {
        zmq::pollitem_t items[] = {{static_cast<void*>(socket_), 0, ZMQ_POLLIN, 0}};
        if (zmq::poll(items, 1, std::chrono::milliseconds(100)) == 0) {
            continue;
        }
        // Request: version, request id, domain, address, routing id, mechanism, credentials.
        std::vector<zmq::message_t> frames;
        do {
            zmq::message_t frame;
            if (!socket_.recv(frame, zmq::recv_flags::none)) {
                break;
            }
            const bool more = frame.more();
            frames.push_back(std::move(frame));
            if (!more) {
                break;
            }
        } while (true);
        if (frames.size() < 6) {
            continue; // not a ZAP request; a REP socket must still answer something
        }
        const std::string request_id = frames[1].to_string();
        const std::string address = frames[3].to_string();
        const std::string mechanism = frames[5].to_string();
        std::string status = "400";
        std::string text = "key not listed";
        std::string user;
        std::string key = "(none)";
        if (mechanism == "CURVE" && frames.size() >= 7) {
            key = z85(frames[6]);
            if (const auto found = keys_.find(key); found != keys_.end()) {
                status = "200";
                text = "OK";
                user = found->second;
            }
        } else {
            text = "CURVE required";
        }
        if (status != "200") {
            ++refused_;
            core::log_warning("coupler", "refused a connection from " + address + " with key " +
                                             key + " (" + mechanism + "): " + text +
                                             "; the run goes on");
        }
        const std::array<std::string, 6> reply{"1.0", request_id, status, text, user, ""};
        for (std::size_t i = 0; i < reply.size(); ++i) {
            socket_.send(zmq::buffer(reply[i]),
                         i + 1 < reply.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
        }
    }
}

} // namespace fsi::coupler
