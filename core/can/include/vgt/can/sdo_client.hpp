#pragma once
// Expedited SDO client (CiA 301) of the CAN master: one queue per node, one transfer on the
// wire per node at a time, a deadline per transfer. Time is passed in, frames go out through a
// function: the logic runs the same on the bus thread and in the fuzz harness.

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>

namespace vgt::can {

class SdoClient {
 public:
  using Time = std::chrono::steady_clock::time_point;
  using Done = std::function<void(bool ok, std::uint32_t value, std::uint32_t abortCode)>;
  using Send = std::function<bool(std::uint32_t id, const std::uint8_t* data, int length)>;

  SdoClient(Send send, int timeoutMs) : send_(std::move(send)), timeoutMs_(timeoutMs) {}

  void request(int node, bool upload, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
               int size, Done done, Time now);
  // A frame from COB-ID 0x580 + node.
  void onResponse(int node, const std::uint8_t* data, int length, Time now);
  // Aborts every transfer whose deadline has passed.
  void onTimers(Time now);
  // The earliest deadline, or Time::max() if nothing waits.
  Time nextDue() const;
  // Drops the queued requests of `node`; the one on the wire finishes.
  void dropQueued(int node);
  void clear(int node);

 private:
  struct Request {
    bool upload;
    std::uint16_t index;
    std::uint8_t sub;
    std::uint32_t value;
    int size;
    Done done;
  };
  struct Queue {
    std::deque<Request> pending;
    bool active = false;
    Time deadline = Time::max();
  };
  void next(int node, Queue& q, Time now);
  void finish(int node, Queue& q, bool ok, std::uint32_t v, std::uint32_t code, Time now);

  Send send_;
  int timeoutMs_;
  std::map<int, Queue> queues_;
};

}  // namespace vgt::can
