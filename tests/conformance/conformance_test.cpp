// The conformance cases as GoogleTest tests: one test per (backend, case), named
// "<backend>.<case>", all sharing one body; and, when vulkan is built in, one agreement test per
// (other backend, case), named "agreement.<backend>.<case>", which runs the case on vulkan and on
// the backend and compares their outputs with each other (conformance::compareBackends). CTest
// runs each as its own process (see CMakeLists.txt), so a device is created once per process,
// lazily, by the first test that needs it.
#include <gtest/gtest.h>

#include <squall/backends.h>
#include <squall/conformance.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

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

// The device of a backend, with its validation layer when SQUALL_REQUIRE_VALIDATION=1 asks for it;
// nullptr with the reason in why.
rhi::Device* usableDevice(const std::string& backend, std::string& why) {
  DeviceSlot& slot = deviceFor(backend);
  if (!slot.device) {
    why = "cannot create a " + backend + " device: " + slot.error;
    return nullptr;
  }
  if (validationRequired() && !slot.device->info().validation) {
    why = "SQUALL_REQUIRE_VALIDATION=1, but the " + backend + " device (" + slot.device->info().deviceName +
          ") runs without its validation layer";
    return nullptr;
  }
  return slot.device.get();
}

class ConformanceTest : public ::testing::Test {
 public:
  ConformanceTest(std::string backend, const conformance::Case* c) : backend_(std::move(backend)), case_(c) {}

  void TestBody() override {
    std::string why;
    rhi::Device* dev = usableDevice(backend_, why);
    if (!dev) FAIL() << why;
    rhi::Device& device = *dev;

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

// The agreement of a backend with vulkan on one case: both run it (validation on), and every
// output both keep is compared under the case's own tolerance. Skipped when either skips.
class AgreementTest : public ::testing::Test {
 public:
  AgreementTest(std::string backend, const conformance::Case* c) : backend_(std::move(backend)), case_(c) {}

  void TestBody() override {
    std::string why;
    rhi::Device* reference = usableDevice(kReference, why);
    if (!reference) FAIL() << why;
    rhi::Device* other = usableDevice(backend_, why);
    if (!other) FAIL() << why;

    const auto outputDir = conformance::defaultOutputDir();
    const conformance::Result a = conformance::runCase(*case_, *reference, outputDir);
    const conformance::Result b = conformance::runCase(*case_, *other, outputDir);
    const conformance::AgreementResult r = conformance::compareBackends(
        a, b, {.referenceBackend = kReference, .otherBackend = backend_, .caseName = case_->name, .outputDir = outputDir});
    RecordProperty("description", case_->description);
    RecordProperty("maxDifference", r.summary());
    switch (r.status) {
      case conformance::Status::Skipped:
        GTEST_SKIP() << r.message;
      case conformance::Status::Failed:
        FAIL() << case_->name << " (" << case_->description << "): " << backend_ << " (" << other->info().deviceName
               << ") disagrees with " << kReference << " (" << reference->info().deviceName << "):\n"
               << r.message;  // names the images written, if any
      case conformance::Status::Passed:
        std::cout << "[ agreement ] " << backend_ << "." << case_->name << " vs " << kReference
                  << ": max difference " << r.summary() << "\n";
        for (const auto& o : r.outputs) std::cout << "  " << o.message << "\n";
        if (!r.message.empty()) std::cout << r.message << "\n";
        break;
    }
  }

  static constexpr const char* kReference = "vulkan";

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
  const std::vector<std::string> backends = squall::builtinBackends();
  if (std::find(backends.begin(), backends.end(), AgreementTest::kReference) != backends.end())
    for (const std::string& backend : backends) {
      if (backend == AgreementTest::kReference) continue;
      const std::string suite = "agreement." + backend;
      for (const conformance::Case& c : conformance::cases())
        ::testing::RegisterTest(suite.c_str(), c.name.c_str(), nullptr, nullptr, __FILE__, __LINE__,
                                [backend, &c]() -> AgreementTest* { return new AgreementTest(backend, &c); });
    }
  return RUN_ALL_TESTS();
}
