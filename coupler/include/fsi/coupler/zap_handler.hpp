#pragma once
// The coupler's ZAP handler (ZeroMQ Authentication Protocol, RFC 27): with CURVE on a tcp://
// endpoint, libzmq asks it about every new connection. It accepts a client whose public key is
// one of the listed ones and tags the connection with that key's role ("fluid" / "solid") as
// its User-Id, which the coupler then checks against the role claimed in the Hello. Refused
// connections are logged with the key and the address; they never reach the coupler's socket.

#include <zmq.hpp>

#include <atomic>
#include <map>
#include <string>
#include <thread>

namespace fsi::coupler {

class ZapHandler {
  public:
    // keys: Z85 public key -> role. Binds inproc://zeromq.zap.01 in `context` (before the
    // ROUTER binds) and answers on a thread of its own until destroyed.
    ZapHandler(zmq::context_t& context, std::map<std::string, std::string> keys);
    ~ZapHandler();
    ZapHandler(const ZapHandler&) = delete;
    ZapHandler& operator=(const ZapHandler&) = delete;

    // Connections refused so far (thread-safe).
    int refused() const { return refused_.load(); }

  private:
    void serve();
    zmq::socket_t socket_;
    std::map<std::string, std::string> keys_;
    std::atomic<bool> stop_{false};
    std::atomic<int> refused_{0};
    std::thread thread_;
};

} // namespace fsi::coupler
