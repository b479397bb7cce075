// squall rhi — what every backend keeps the same way, implemented once: the serials of
// submissions in flight, the timestamps kept (one retention rule, shared with Device::timings),
// mip sizes (on rhi::mipExtent, which the CPU runtime uses too) and the names of objects in
// errors.
#pragma once

#include <squall/rhi/types.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

namespace squall::rhi::backend {

// ---------------------------------------------------------------------------------------------
// A texture's mip level: width, height and (3D textures) depth; depth is 1 for other types.
struct MipSize {
  uint32_t width = 1, height = 1, depth = 1;
};
constexpr MipSize mipSize(const TextureDesc& d, uint32_t mip) {
  return {mipExtent(d.width, mip), mipExtent(d.height, mip),
          d.type == TextureType::Tex3D ? mipExtent(d.depth, mip) : 1u};
}

// "texture 'name'", or "texture (unnamed)": how errors name an object.
std::string describeObject(std::string_view kind, std::string_view name);

// ---------------------------------------------------------------------------------------------
// Submissions in flight, oldest first, with the serials the Driver interface promises: 1, 2,
// 3, ... in submission order, and completed() the highest serial up to which every submission
// has completed. Work is a backend's per-submission state (fences, command buffers, queries).
template <class Work>
class InFlight {
 public:
  SubmitId lastSubmitted() const { return last_; }
  SubmitId next() const { return last_ + 1; }  // the serial push() gives next
  SubmitId completed() const { return queue_.empty() ? last_ : queue_.front().serial - 1; }

  SubmitId push(std::unique_ptr<Work> work) {
    queue_.push_back({++last_, std::move(work)});
    return last_;
  }

  // Retires, oldest first, each submission that isDone(Work&) says has completed, up to the first
  // that has not: retire(SubmitId, std::unique_ptr<Work>) takes it. Returns completed().
  template <class IsDone, class Retire>
  SubmitId retireCompleted(IsDone&& isDone, Retire&& retire) {
    while (!queue_.empty() && isDone(*queue_.front().work)) {
      Entry e = std::move(queue_.front());
      queue_.pop_front();
      retire(e.serial, std::move(e.work));
    }
    return completed();
  }

  // f(SubmitId, Work&) for each submission up to `serial` still in flight, oldest first.
  template <class F>
  void forEachUpTo(SubmitId serial, F&& f) const {
    for (const Entry& e : queue_) {
      if (e.serial > serial) break;
      f(e.serial, *e.work);
    }
  }

  // Hands every submission still in flight to f(SubmitId, std::unique_ptr<Work>), oldest first
  // (a driver's destructor, once the device is idle).
  template <class F>
  void drain(F&& f) {
    while (!queue_.empty()) {
      Entry e = std::move(queue_.front());
      queue_.pop_front();
      f(e.serial, std::move(e.work));
    }
  }

 private:
  struct Entry {
    SubmitId serial;
    std::unique_ptr<Work> work;
  };
  std::deque<Entry> queue_;
  SubmitId last_ = 0;
};

// ---------------------------------------------------------------------------------------------
// How many submissions with timestamps keep their timings: the one retention rule, held by the
// rhi for pass names and by every driver for timestamps (both through KeptTimings, so they keep
// the same submissions).
constexpr size_t kKeptTimedSubmissions = 64;

[[noreturn]] void throwTimingsNoLongerKept(SubmitId serial, SubmitId oldestKept);

// Per-submission results of the last kKeptTimedSubmissions submissions that had timestamps.
// Asking for an older submission is an error that says so, never an empty answer: once results
// were dropped, "had no timestamps" and "no longer kept" cannot be told apart.
template <class T>
class KeptTimings {
 public:
  // Serials come in increasing order.
  void keep(SubmitId serial, T value) {
    kept_.emplace_back(serial, std::move(value));
    if (kept_.size() > kKeptTimedSubmissions) {
      droppedThrough_ = kept_.front().first;
      kept_.pop_front();
    }
  }

  // The results of `serial`, or nullptr when it had none. Throws Error when it is older than what
  // is kept.
  const T* find(SubmitId serial) const {
    if (serial != 0 && serial <= droppedThrough_) throwTimingsNoLongerKept(serial, kept_.front().first);
    auto it = std::lower_bound(kept_.begin(), kept_.end(), serial,
                               [](const auto& entry, SubmitId s) { return entry.first < s; });
    return it != kept_.end() && it->first == serial ? &it->second : nullptr;
  }

 private:
  std::deque<std::pair<SubmitId, T>> kept_;  // in serial order
  SubmitId droppedThrough_ = 0;             // the newest serial whose results were dropped
};

}  // namespace squall::rhi::backend
