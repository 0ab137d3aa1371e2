#pragma once
// BufferPool: reusable byte buffers for frames that cross threads (readback -> encoder), so a
// 1080p pipeline does not allocate and page-fault 3 MB per frame. A buffer returns to the pool
// when its last shared_ptr goes away, even after the pool itself is gone.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

namespace lapar {

class BufferPool {
 public:
  explicit BufferPool(size_t buffer_bytes, size_t max_idle = 8)
      : state_(std::make_shared<State>()) {
    state_->bytes = buffer_bytes;
    state_->max_idle = max_idle;
  }

  std::shared_ptr<std::vector<uint8_t>> acquire() {
    std::vector<uint8_t>* buffer = nullptr;
    {
      std::lock_guard lock(state_->mutex);
      if (!state_->idle.empty()) {
        buffer = state_->idle.back().release();
        state_->idle.pop_back();
      }
    }
    if (!buffer) buffer = new std::vector<uint8_t>(state_->bytes);
    std::weak_ptr<State> weak = state_;
    return std::shared_ptr<std::vector<uint8_t>>(buffer, [weak](std::vector<uint8_t>* b) {
      if (auto state = weak.lock()) {
        std::lock_guard lock(state->mutex);
        if (state->idle.size() < state->max_idle) {
          state->idle.emplace_back(b);
          return;
        }
      }
      delete b;
    });
  }

  size_t bufferBytes() const { return state_->bytes; }

 private:
  struct State {
    std::mutex mutex;
    size_t bytes = 0;
    size_t max_idle = 8;
    std::vector<std::unique_ptr<std::vector<uint8_t>>> idle;
  };
  std::shared_ptr<State> state_;
};

}  // namespace lapar
