#include "fsi/coupling/link_session.hpp"

#include <sstream>
#include <variant>

namespace fsi::coupling {

std::string LinkSession::seal(Envelope envelope) {
    const bool sequenced = !std::holds_alternative<Heartbeat>(envelope.body);
    envelope.sequence = sequenced ? next_ : 0;
    envelope.ack = received_;
    std::string bytes = encode(envelope);
    if (sequenced) {
        kept_.push_back({next_, bytes});
        ++next_;
    }
    return bytes;
}

LinkSession::Arrival LinkSession::accept(const Envelope& envelope) {
    while (!kept_.empty() && kept_.front().sequence <= envelope.ack) {
        kept_.pop_front();
    }
    if (envelope.sequence == 0) {
        return Arrival::deliver; // a Heartbeat: carries only the ack (and maybe resync)
    }
    if (envelope.sequence <= received_) {
        return Arrival::duplicate;
    }
    if (envelope.sequence > received_ + 1) {
        return Arrival::gap;
    }
    received_ = envelope.sequence;
    return Arrival::deliver;
}

std::vector<std::string> LinkSession::unacknowledged() const {
    std::vector<std::string> out;
    out.reserve(kept_.size());
    for (const Kept& k : kept_) {
        out.push_back(k.bytes);
    }
    return out;
}

std::string seconds(double value) {
    std::ostringstream text;
    text.precision(3);
    text << value << " s";
    return text.str();
}

} // namespace fsi::coupling
