// The out-of-line parts of backend_support.h.
#include <squall/rhi/backend_support.h>

namespace squall::rhi::backend {

std::string describeObject(std::string_view kind, std::string_view name) {
  return std::string(kind) + (name.empty() ? " (unnamed)" : " '" + std::string(name) + "'");
}

void throwTimingsNoLongerKept(SubmitId serial, SubmitId oldestKept) {
  throw Error("timings of submission " + std::to_string(serial) +
              " are no longer kept: a device keeps those of its last " + std::to_string(kKeptTimedSubmissions) +
              " submissions with timestamps (the oldest kept is submission " + std::to_string(oldestKept) +
              "); read them with Device::timings before submitting that many more");
}

}  // namespace squall::rhi::backend
