// squall rhi — ownership of a handle: destroyed with its owner, so whoever makes objects keeps
// no list of what to destroy (a constructor that throws half way leaves nothing behind).
//
//   rhi::Owned<rhi::Pipeline> pipeline{device, device.createPipeline(desc)};
//   cmd.setPipeline(pipeline);  // converts to the handle
#pragma once

#include <squall/rhi/device.h>

#include <utility>

namespace squall::rhi {

template <class H>
class Owned {
 public:
  Owned() = default;
  Owned(Device& device, H handle) : device_(&device), handle_(handle) {}
  Owned(Owned&& o) noexcept : device_(o.device_), handle_(std::exchange(o.handle_, H{})) {}
  Owned& operator=(Owned&& o) noexcept {
    if (this != &o) {
      reset();
      device_ = o.device_;
      handle_ = std::exchange(o.handle_, H{});
    }
    return *this;
  }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
  ~Owned() { reset(); }

  void reset() {
    if (handle_) device_->destroy(handle_);
    handle_ = H{};
  }
  H get() const { return handle_; }
  operator H() const { return handle_; }  // NOLINT: an owned handle is used where the handle is
  explicit operator bool() const { return bool(handle_); }

 private:
  Device* device_ = nullptr;
  H handle_{};
};

}  // namespace squall::rhi
