#pragma once
// The two wait-free hand-overs between the control thread and everyone else. The control
// thread is always the writer and never waits; readers may serialize among themselves.
//
// TripleBuffer: the writer fills its private back buffer, then swaps it with the shared middle
// one in a single atomic exchange; a reader swaps the middle into its private front buffer
// when it is newer. Each side owns one buffer at any moment, so a reader always sees one whole
// cycle's state (no torn snapshot) and the writer never blocks, whatever the reader does.
//
// SpscRing: a bounded single-producer single-consumer queue. A full ring drops the new item
// (and counts it) instead of waiting: an event lost is better than a late control cycle.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace vgt {

template <typename T>
class TripleBuffer {
 public:
  // Writer side: the buffer to fill this cycle.
  T& back() { return buffers_[back_]; }
  // Writer side: make back() the newest state.
  void publish() {
    const std::uint8_t prev =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = prev & kIndex;
  }
  // Reader side (one reader at a time): the newest published state.
  const T& read() {
    if (middle_.load(std::memory_order_acquire) & kFresh) {
      const std::uint8_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = prev & kIndex;
    }
    return buffers_[front_];
  }
  // Before any thread runs: set all three to the same value.
  void initialize(const T& v) {
    for (auto& b : buffers_) b = v;
  }

 private:
  static constexpr std::uint8_t kIndex = 0x3, kFresh = 0x4;
  std::array<T, 3> buffers_{};
  std::uint8_t back_ = 0;                // writer's
  std::atomic<std::uint8_t> middle_{1};  // shared
  std::uint8_t front_ = 2;               // reader's
};

template <typename T, std::size_t N>
class SpscRing {
  static_assert((N & (N - 1)) == 0, "capacity must be a power of two");

 public:
  // Producer: false (and counted) if the ring is full.
  bool push(const T& v) {
    const std::uint64_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) >= N) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    items_[h & (N - 1)] = v;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  // Consumer.
  bool pop(T& out) {
    const std::uint64_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    out = items_[t & (N - 1)];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

  // The same hand-off in place, for an item too large to build and then copy.
  // Producer: the free slot to fill, or nullptr if the ring is full (not counted: the caller
  // decides); commit() hands it over.
  T* claim() {
    const std::uint64_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) >= N) return nullptr;
    return &items_[h & (N - 1)];
  }
  void commit() {
    head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }
  // Consumer: the oldest item, or nullptr if empty; release() frees its slot.
  const T* front() const {
    const std::uint64_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return nullptr;
    return &items_[t & (N - 1)];
  }
  void release() {
    tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }

 private:
  std::array<T, N> items_{};
  std::atomic<std::uint64_t> head_{0}, tail_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace vgt
