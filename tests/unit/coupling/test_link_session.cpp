// Delivery across a re-made connection (coupling/include/fsi/coupling/link_session.hpp): two
// ends exchanging through a "wire" that can lose what is in flight. Whatever is lost is sent
// again, nothing is delivered twice, and the order is kept.
#include "fsi/coupling/link_session.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace fsi::coupling;

namespace {

Envelope advanced(std::int64_t window) {
    return Envelope{kProtocolVersion, window, 0, Advanced{static_cast<double>(window), {}, 1, 0.0}};
}

// Deliver `bytes` to `to`; returns the window of a delivered Advanced, -1 otherwise.
std::int64_t arrive(LinkSession& to, const std::string& bytes, LinkSession::Arrival* how) {
    const Envelope envelope = decode(bytes, "peer");
    *how = to.accept(envelope);
    return *how == LinkSession::Arrival::deliver && envelope.sequence != 0 ? envelope.window : -1;
}

} // namespace

TEST(CouplingLinkSession, MessagesAreNumberedAndHeartbeatsAreNot) {
    LinkSession a;
    const Envelope first = decode(a.seal(advanced(1)), "a");
    const Envelope beat = decode(a.seal(Envelope{kProtocolVersion, 1, 0, Heartbeat{}}), "a");
    const Envelope second = decode(a.seal(advanced(2)), "a");
    EXPECT_EQ(first.sequence, 1u);
    EXPECT_EQ(beat.sequence, 0u);
    EXPECT_EQ(second.sequence, 2u);
    EXPECT_EQ(a.unacknowledged_count(), 2u); // the Heartbeat is not kept
}

TEST(CouplingLinkSession, AnAckForgetsWhatItAcknowledges) {
    LinkSession a;
    LinkSession b;
    LinkSession::Arrival how{};
    EXPECT_EQ(arrive(b, a.seal(advanced(1)), &how), 1);
    EXPECT_EQ(arrive(b, a.seal(advanced(2)), &how), 2);
    EXPECT_EQ(a.unacknowledged_count(), 2u);
    // b's answer carries ack = 2: a forgets both.
    (void)arrive(a, b.seal(Envelope{kProtocolVersion, 2, 0, Heartbeat{}}), &how);
    EXPECT_EQ(how, LinkSession::Arrival::deliver);
    EXPECT_EQ(a.unacknowledged_count(), 0u);
}

TEST(CouplingLinkSession, MessageSentAgainAfterAReconnectIsDroppedAsADuplicate) {
    LinkSession a;
    LinkSession b;
    LinkSession::Arrival how{};
    EXPECT_EQ(arrive(b, a.seal(advanced(1)), &how), 1);
    // The ack never reached a (the connection broke): a sends window 1 again.
    const std::vector<std::string> again = a.unacknowledged();
    ASSERT_EQ(again.size(), 1u);
    EXPECT_EQ(arrive(b, again[0], &how), -1);
    EXPECT_EQ(how, LinkSession::Arrival::duplicate);
    EXPECT_EQ(b.last_received(), 1u);
}

TEST(CouplingLinkSession, LostMessageIsDetectedAsAGapAndDeliveredInOrderWhenSentAgain) {
    LinkSession a;
    LinkSession b;
    LinkSession::Arrival how{};
    const std::string lost = a.seal(advanced(1)); // in flight when the connection broke
    (void)lost;
    EXPECT_EQ(arrive(b, a.seal(advanced(2)), &how), -1); // queued, arrives after the reconnect
    EXPECT_EQ(how, LinkSession::Arrival::gap);
    EXPECT_EQ(b.last_received(), 0u);
    // b asks for a resend; a sends everything not acknowledged, oldest first.
    std::vector<std::int64_t> delivered;
    for (const std::string& bytes : a.unacknowledged()) {
        const std::int64_t window = arrive(b, bytes, &how);
        if (window >= 0) {
            delivered.push_back(window);
        }
    }
    EXPECT_EQ(delivered, (std::vector<std::int64_t>{1, 2}));
    EXPECT_EQ(b.last_received(), 2u);
}

TEST(CouplingLinkSession, SequenceAckAndResyncSurviveTheWireFormat) {
    Envelope envelope = advanced(7);
    envelope.sequence = 123456789012345ull;
    envelope.ack = 98765432109876ull;
    envelope.resync = true;
    const Envelope back = decode(encode(envelope), "peer");
    EXPECT_EQ(back.sequence, envelope.sequence);
    EXPECT_EQ(back.ack, envelope.ack);
    EXPECT_TRUE(back.resync);
}
