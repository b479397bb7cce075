// The one way a test gets a device: the API validation on (and required to be active under
// SQUALL_REQUIRE_VALIDATION=1, as build.sh runs every stage), and its messages checked against
// the allow-list when the device goes away, so no test can forget to read them.
// (tests/support/check_devices.cmake fails the suite if a test creates a device another way.)
#pragma once

#include <squall/backends.h>
#include <squall/conformance.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>

namespace squall::test {

inline bool validationRequired() {
  const char* v = std::getenv("SQUALL_REQUIRE_VALIDATION");
  return v && std::string(v) == "1";
}

// Waits for the device, then fails the running test on every message outside the allow-list.
inline void expectNoValidationMessages(rhi::Device& d) {
  d.waitIdle();
  for (const auto& m : d.takeMessages())
    if (!conformance::isAllowed(m, conformance::validationAllowList())) ADD_FAILURE() << "validation: " << m;
}

struct CheckMessagesThenDestroy {
  void operator()(rhi::Device* d) const {
    if (!d) return;
    expectNoValidationMessages(*d);
    delete d;
  }
};

// A device that checks its validation messages before it is destroyed (at the end of the test
// that holds it); reset() it early to check them at a chosen point.
using TestDevice = std::unique_ptr<rhi::Device, CheckMessagesThenDestroy>;

inline TestDevice validatedDevice(rhi::DeviceDesc desc) {
  desc.validation = true;
  TestDevice d(createDevice(desc).release());
  if (validationRequired() && !d->info().validation)
    ADD_FAILURE() << "SQUALL_REQUIRE_VALIDATION=1 but the validation layer is not active on " << desc.backend;
  return d;
}

inline TestDevice validatedDevice(const std::string& backend) { return validatedDevice(rhi::DeviceDesc{.backend = backend}); }

}  // namespace squall::test
