// What the frame tests share: a device with the API validation on (required to be active under
// SQUALL_REQUIRE_VALIDATION=1, as build.sh runs them), and the check that it reported nothing
// outside the allow-list.
#pragma once

#include <squall/backends.h>
#include <squall/conformance.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>

namespace squall::techniques::test {

inline std::unique_ptr<rhi::Device> validatedDevice(const std::string& backend) {
  auto d = createDevice({.backend = backend, .validation = true});
  const char* require = std::getenv("SQUALL_REQUIRE_VALIDATION");
  if (require && std::string(require) == "1" && !d->info().validation)
    ADD_FAILURE() << "SQUALL_REQUIRE_VALIDATION=1 but validation is not active on " << backend;
  return d;
}

inline void expectNoValidationMessages(rhi::Device& d) {
  d.waitIdle();
  for (const auto& m : d.takeMessages())
    if (!conformance::isAllowed(m, conformance::validationAllowList())) ADD_FAILURE() << "validation: " << m;
}

}  // namespace squall::techniques::test
