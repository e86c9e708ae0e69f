#include "vgt/can/sdo_client.hpp"

#include "vgt/can/canopen.hpp"

namespace vgt::can {

void SdoClient::request(int node, bool upload, std::uint16_t index, std::uint8_t sub,
                        std::uint32_t value, int size, Done done, Time now) {
  Queue& q = queues_[node];
  q.pending.push_back({upload, index, sub, value, size, std::move(done)});
  next(node, q, now);
}

void SdoClient::next(int node, Queue& q, Time now) {
  if (q.active || q.pending.empty()) return;
  const Request& r = q.pending.front();
  const sdo::Frame f = r.upload ? sdo::uploadRequest(r.index, r.sub)
                                : sdo::downloadRequest(r.index, r.sub, r.value, r.size);
  q.active = true;
  q.deadline = now + std::chrono::milliseconds(timeoutMs_);
  if (!send_(cobSdoRx(node), f.data(), 8)) finish(node, q, false, 0, sdo::kAbortGeneral, now);
}

void SdoClient::finish(int node, Queue& q, bool ok, std::uint32_t v, std::uint32_t code, Time now) {
  Request r = std::move(q.pending.front());
  q.pending.pop_front();
  q.active = false;
  q.deadline = Time::max();
  if (r.done) r.done(ok, v, code);
  next(node, q, now);
}

void SdoClient::onResponse(int node, const std::uint8_t* d, int len, Time now) {
  auto it = queues_.find(node);
  if (it == queues_.end() || !it->second.active) return;
  Queue& q = it->second;
  const auto m = sdo::decode(d, len, true);
  if (!m) return;
  const Request& r = q.pending.front();
  if (m->index != r.index || m->sub != r.sub) return;  // an answer to someone else's request
  switch (m->kind) {
    case sdo::Message::Kind::Abort:
      finish(node, q, false, 0, m->value, now);
      break;
    case sdo::Message::Kind::UploadResponse:
      if (r.upload) finish(node, q, true, m->value, 0, now);
      break;
    case sdo::Message::Kind::DownloadResponse:
      if (!r.upload) finish(node, q, true, 0, 0, now);
      break;
    default:
      break;
  }
}

void SdoClient::onTimers(Time now) {
  for (auto& [node, q] : queues_) {
    if (!q.active || now < q.deadline) continue;
    const Request& r = q.pending.front();
    // CiA 301: the client aborts a transfer it gives up on, so that the server forgets it too.
    const sdo::Frame f = sdo::abort(r.index, r.sub, sdo::kAbortTimeout);
    send_(cobSdoRx(node), f.data(), 8);
    finish(node, q, false, 0, sdo::kAbortTimeout, now);
  }
}

SdoClient::Time SdoClient::nextDue() const {
  Time t = Time::max();
  for (const auto& [node, q] : queues_)
    if (q.active && q.deadline < t) t = q.deadline;
  return t;
}

void SdoClient::dropQueued(int node) {
  auto it = queues_.find(node);
  if (it == queues_.end()) return;
  Queue& q = it->second;
  while (q.pending.size() > (q.active ? 1u : 0u)) q.pending.pop_back();
}

void SdoClient::clear(int node) {
  auto it = queues_.find(node);
  if (it == queues_.end()) return;
  // The transfer on the wire is forgotten: its answer will not match anything.
  it->second.pending.clear();
  it->second.active = false;
  it->second.deadline = Time::max();
}

}  // namespace vgt::can
