// The conformance cases as GoogleTest tests: one test per (backend, case), named
// "<backend>.<case>", all sharing one body. CTest runs each as its own process (see
// CMakeLists.txt), so a device is created once per process, lazily, by the first test that runs.
#include <gtest/gtest.h>

#include <squall/backends.h>
#include <squall/conformance.h>

#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <string>

namespace {

namespace conformance = squall::conformance;
namespace rhi = squall::rhi;

struct DeviceSlot {
  std::unique_ptr<rhi::Device> device;
  std::string error;  // why it could not be created (remembered: not retried per test)
};

DeviceSlot& deviceFor(const std::string& backend) {
  static std::map<std::string, DeviceSlot> slots;
  auto [it, inserted] = slots.try_emplace(backend);
  if (inserted) {
    try {
      it->second.device = squall::createDevice({.backend = backend, .validation = true});
    } catch (const std::exception& e) {
      it->second.error = e.what();
    }
  }
  return it->second;
}

bool validationRequired() {
  const char* v = std::getenv("SQUALL_REQUIRE_VALIDATION");
  return v && std::string(v) == "1";
}

class ConformanceTest : public ::testing::Test {
 public:
  ConformanceTest(std::string backend, const conformance::Case* c) : backend_(std::move(backend)), case_(c) {}

  void TestBody() override {
    DeviceSlot& slot = deviceFor(backend_);
    if (!slot.device) FAIL() << "cannot create a " << backend_ << " device: " << slot.error;
    rhi::Device& device = *slot.device;
    if (validationRequired() && !device.info().validation)
      FAIL() << "SQUALL_REQUIRE_VALIDATION=1, but the " << backend_ << " device (" << device.info().deviceName
             << ") runs without its validation layer";

    const conformance::Result r = conformance::runCase(*case_, device, conformance::defaultOutputDir());
    RecordProperty("description", case_->description);
    if (!r.errorUnit.empty()) {
      RecordProperty("maxError", std::to_string(r.maxError));
      RecordProperty("errorUnit", r.errorUnit);
    }
    switch (r.status) {
      case conformance::Status::Skipped:
        GTEST_SKIP() << r.message;
      case conformance::Status::Failed:
        FAIL() << case_->name << " (" << case_->description << ") on " << device.info().deviceName << ":\n"
               << r.message;  // names the images written, if any
      case conformance::Status::Passed:
        std::cout << "[ conformance ] " << backend_ << "." << case_->name << ": passed";
        if (!r.errorUnit.empty()) std::cout << ", max error " << r.maxError << " " << r.errorUnit;
        if (!r.message.empty()) std::cout << "\n" << r.message;
        std::cout << "\n";
        break;
    }
  }

 private:
  std::string backend_;
  const conformance::Case* case_;
};

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // Registered before RUN_ALL_TESTS and without creating devices: --gtest_list_tests (CTest's
  // discovery at build time) needs no GPU or driver.
  for (const std::string& backend : squall::builtinBackends())
    for (const conformance::Case& c : conformance::cases())
      ::testing::RegisterTest(backend.c_str(), c.name.c_str(), nullptr, nullptr, __FILE__, __LINE__,
                              [backend, &c]() -> ConformanceTest* { return new ConformanceTest(backend, &c); });
  return RUN_ALL_TESTS();
}
