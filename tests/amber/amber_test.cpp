// One AmberScript file on one backend, or one malformed file, as a GoogleTest test that CTest
// runs once per (file, backend) (tests/amber/CMakeLists.txt):
//
//   squall_amber_tests --script F --backend B [--allow-skip REGEX]
//       passes when the script passes; a skip whose reason matches REGEX is a GoogleTest skip
//       (CTest: skipped), any other skip or a failure fails the test.
//   squall_amber_tests --script F --backend B --expect-failure REGEX
//       a negative control: passes only when the script fails and its message (line, expected,
//       actual, largest difference) matches REGEX.
//   squall_amber_tests --script F [--backend B] --expect-error REGEX
//       a malformed script: passes only when parsing (or running, with --backend) throws
//       squall::Error whose text matches REGEX (the file and line), and nothing crashes.
//   --pipeline-cache DIR: the cpu backend's folder of shaders compiled at run time
//       (DeviceDesc::pipelineCache; CTest gives every amber test one folder in the build tree).
//   squall_amber_tests --gtest_filter=AmberCpu.* --precompile DIR [--precompile DIR...]
//       --pipeline-cache DIR: compiles every script's shaders in DIRs for the cpu backend with
//       one run of the compiler into that cache (the fixture of the cpu amber tests: each of
//       them then loads its shaders instead of compiling them).
//
// The layout tests (AmberLayout.*) check the std140/std430 offsets against the GLSL spec's rules.
#include <squall/amber.h>
#include <squall/test/device.h>

#include "layout.h"
#include "script.h"

#ifdef SQUALL_HAVE_CPU
#include <squall/backends/cpu_jit.h>
#endif

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
// GCC 12 with ASan at -O1 reports -Wmaybe-uninitialized inside <regex>'s std::function (a false
// positive in libstdc++, not in this file).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <regex>
#pragma GCC diagnostic pop
#include <string>
#include <vector>

namespace {

namespace amber = squall::amber;

struct Args {
  std::string script, backend, allowSkip, expectFailure, expectError, corpus, pipelineCache;
  std::vector<std::string> precompile;
  bool expectErrorGiven = false, expectFailureGiven = false;
} args;

bool matches(const std::string& text, const std::string& regex) {
  return std::regex_search(text, std::regex(regex, std::regex::ECMAScript));
}

TEST(Amber, Script) {
  if (args.script.empty()) GTEST_SKIP() << "no --script given";
  if (args.expectErrorGiven) {
    try {
      auto script = amber::parseFile(args.script);
      if (!args.backend.empty()) {
        auto device = squall::test::validatedDevice({.backend = args.backend, .pipelineCache = args.pipelineCache});
        const amber::Result r = amber::run(*script, *device);
        FAIL() << "expected an error matching '" << args.expectError << "', the script ran: " << amber::toString(r.status)
               << " " << r.message;
      }
      FAIL() << "expected an error matching '" << args.expectError << "', the script parsed"
             << (amber::parseSkipReason(*script).empty() ? "" : " (skipped: " + amber::parseSkipReason(*script) + ")");
    } catch (const squall::Error& e) {
      EXPECT_TRUE(matches(e.what(), args.expectError)) << "the error\n  " << e.what() << "\ndoes not match '" << args.expectError << "'";
    }
    return;
  }
  ASSERT_FALSE(args.backend.empty()) << "--backend is needed to run a script";
  auto script = amber::parseFile(args.script);
  auto device = squall::test::validatedDevice({.backend = args.backend, .pipelineCache = args.pipelineCache});
  const amber::Result r = amber::run(*script, *device);
  RecordProperty("amberStatus", amber::toString(r.status));
  if (args.expectFailureGiven) {
    ASSERT_EQ(r.status, amber::Status::Failed) << "a negative control must fail; it " << amber::toString(r.status) << ": " << r.message;
    EXPECT_TRUE(matches(r.message, args.expectFailure)) << "the failure\n  " << r.message << "\ndoes not match '" << args.expectFailure << "'";
    std::cout << "failed as expected:\n" << r.message << "\n";
    return;
  }
  switch (r.status) {
    case amber::Status::Passed: return;
    case amber::Status::Skipped:
      if (!args.allowSkip.empty() && matches(r.message, args.allowSkip)) GTEST_SKIP() << r.message;
      FAIL() << "skipped, which this backend must not be for this script: " << r.message;
    case amber::Status::Failed: FAIL() << r.message;
  }
}

// The cpu backend's shaders of every script, compiled at once into the amber tests' cache.
TEST(AmberCpu, PrecompileTheScriptsShaders) {
  if (args.precompile.empty()) GTEST_SKIP() << "no --precompile given";
#ifdef SQUALL_HAVE_CPU
  ASSERT_FALSE(args.pipelineCache.empty()) << "--pipeline-cache is needed";
  std::vector<squall::backends::cpu::ShaderSource> shaders;
  for (const auto& dir : args.precompile)
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path().extension() != ".amber") continue;
      const auto script = amber::parseFile(entry.path().string());
      for (const auto& d : script->shaders) shaders.push_back({d.name, d.spirv});
    }
  const auto before = squall::backends::cpu::jitStats();
  const size_t compiled = squall::backends::cpu::precompileShaders(shaders, args.pipelineCache);
  std::cout << shaders.size() << " shaders, " << compiled << " compiled (the rest cached already or built in), "
            << squall::backends::cpu::jitStats().compiles - before.compiles << " compiler runs\n";
  EXPECT_LE(squall::backends::cpu::jitStats().compiles - before.compiles, 1u);
#else
  GTEST_SKIP() << "the cpu backend is not built";
#endif
}

// Every script of the corpus cut short after each of its lines, and after a byte in the middle
// of a line: each prefix parses, is skipped or is an Error naming the file and a line; never
// another exception or a crash (under ASan/UBSan in build.sh's second stage).
TEST(AmberRobustness, TruncatedScriptsAreErrorsNamingALine) {
  if (args.corpus.empty()) GTEST_SKIP() << "no --corpus given";
  size_t files = 0, prefixes = 0, errors = 0;
  for (const auto& entry : std::filesystem::directory_iterator(args.corpus)) {
    if (entry.path().extension() != ".amber") continue;
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ++files;
    std::vector<size_t> cuts;
    for (size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') cuts.push_back(i + 1), cuts.push_back(i / 2 + 1);
    for (const size_t cut : cuts) {
      const std::string name = entry.path().filename().string();
      ++prefixes;
      try {
        (void)amber::parseText(std::string_view(text).substr(0, cut), name);
      } catch (const squall::Error& e) {
        ++errors;
        EXPECT_TRUE(matches(e.what(), "^" + name + ":[0-9]+: ")) << "cut at byte " << cut << ": " << e.what();
      }
    }
  }
  EXPECT_GT(files, 0u);
  std::cout << files << " files, " << prefixes << " prefixes, " << errors << " errors\n";
}

// std140/std430 (GLSL 4.60, 7.6.2.2): offsets and strides worked out by hand from the rules.
TEST(AmberLayout, Std430PacksVec3ToSixteenBytes) {
  amber::DataType t;
  ASSERT_TRUE(amber::parseDataType("vec3<float>", t));
  const amber::Layout l = amber::layoutOf(t, amber::LayoutRule::Std430);
  ASSERT_EQ(l.components.size(), 3u);
  EXPECT_EQ(l.components[2].offset, 8u);
  EXPECT_EQ(l.stride, 16u);  // a vec3 aligns to 4N
}

TEST(AmberLayout, Std140MatrixColumnsAndArraysPadToVec4) {
  amber::DataType m;
  ASSERT_TRUE(amber::parseDataType("mat2x2<float>", m));
  const amber::Layout l140 = amber::layoutOf(m, amber::LayoutRule::Std140);
  ASSERT_EQ(l140.components.size(), 4u);
  EXPECT_EQ(l140.components[2].offset, 16u);  // column 1 starts at a vec4 boundary
  EXPECT_EQ(l140.stride, 32u);
  const amber::Layout l430 = amber::layoutOf(m, amber::LayoutRule::Std430);
  EXPECT_EQ(l430.components[2].offset, 8u);
  EXPECT_EQ(l430.stride, 16u);
  amber::DataType a;
  ASSERT_TRUE(amber::parseDataType("int32[]", a));
  EXPECT_EQ(amber::layoutOf(a, amber::LayoutRule::Std140).stride, 16u);
  EXPECT_EQ(amber::layoutOf(a, amber::LayoutRule::Std430).stride, 4u);
}

TEST(AmberLayout, StructMembersAlignToThemselves) {
  amber::DataType f, v;
  ASSERT_TRUE(amber::parseDataType("float", f));
  ASSERT_TRUE(amber::parseDataType("vec4<float>", v));
  amber::DataType s;
  s.name = "S";
  s.members = {{"a", f}, {"b", v}, {"c", f}};
  const amber::Layout l = amber::layoutOf(s, amber::LayoutRule::Std430);
  ASSERT_EQ(l.components.size(), 6u);
  EXPECT_EQ(l.components[1].offset, 16u);  // b aligns to 16
  EXPECT_EQ(l.components[5].offset, 32u);
  EXPECT_EQ(l.stride, 48u);  // 36 rounded up to the struct's alignment, 16
}

TEST(AmberLayout, NotADataType) {
  amber::DataType t;
  EXPECT_FALSE(amber::parseDataType("vec5<float>", t));
  EXPECT_FALSE(amber::parseDataType("mat2x2<half>", t));
  EXPECT_FALSE(amber::parseDataType("vec3<float", t));
  EXPECT_FALSE(amber::parseDataType("", t));
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc % 2 == 0) {
    std::cerr << "squall_amber_tests: options come in pairs (--script F --backend B ...)\n";
    return 2;
  }
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--script") args.script = v;
    else if (k == "--backend") args.backend = v;
    else if (k == "--allow-skip") args.allowSkip = v;
    else if (k == "--expect-failure") args.expectFailure = v, args.expectFailureGiven = true;
    else if (k == "--expect-error") args.expectError = v, args.expectErrorGiven = true;
    else if (k == "--corpus") args.corpus = v;
    else if (k == "--pipeline-cache") args.pipelineCache = v;
    else if (k == "--precompile") args.precompile.push_back(v);
    else {
      std::cerr << "squall_amber_tests: unknown argument " << k << "\n";
      return 2;
    }
  }
  return RUN_ALL_TESTS();
}
