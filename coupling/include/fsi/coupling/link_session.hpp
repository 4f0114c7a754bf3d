#pragma once
// Delivery over a connection that may break and be re-made (a TCP reset by a NAT, a firewall
// or a router restart): the bookkeeping of one end of one link, without sockets.
//
// Every message but a Heartbeat gets the next sequence number (1, 2, ...) and is kept until
// the other side acknowledges it; every message carries the highest sequence number received
// in order (the ack). A receiver delivers only the next number in order: an old one is a
// duplicate (dropped), a later one means something was lost (dropped too, and the receiver
// asks for a resend). When the connection is re-made, or when asked, the sender sends again
// what is not acknowledged, in order. So a connection that breaks and is re-made loses and
// repeats nothing. docs/coupling.md, "Connections".

#include "fsi/coupling/messages.hpp"

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace fsi::coupling {

class LinkSession {
  public:
    enum class Arrival {
        deliver,   // the next message in order (or an unsequenced Heartbeat): use it
        duplicate, // seen before (sent again after a reconnect): drop it
        gap        // a later one: something was lost; drop it and ask for a resend
    };

    // Stamp `envelope` (its sequence number unless it is a Heartbeat, and the ack), encode
    // it, and keep the bytes of a sequenced message until acknowledged. Returns the bytes.
    std::string seal(Envelope envelope);

    // An envelope that arrived: take its ack (forget what it acknowledges) and classify it.
    Arrival accept(const Envelope& envelope);

    // Bytes of every message not yet acknowledged, oldest first (to send again).
    std::vector<std::string> unacknowledged() const;
    std::size_t unacknowledged_count() const { return kept_.size(); }

    std::uint64_t last_sent() const { return next_ - 1; }
    std::uint64_t last_received() const { return received_; }

  private:
    struct Kept {
        std::uint64_t sequence;
        std::string bytes;
    };
    std::uint64_t next_ = 1;     // sequence number of the next sequenced message
    std::uint64_t received_ = 0; // highest sequence number received in order
    std::deque<Kept> kept_;      // sent, not acknowledged
};

// "0.125 s", "30 s": a duration for messages (3 significant digits).
std::string seconds(double value);

} // namespace fsi::coupling
