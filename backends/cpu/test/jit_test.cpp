// SPIR-V at run time on the CPU backend (backends/cpu/src/jit): modules assembled here, which no
// build-time translation knows, are translated, compiled, loaded and cached when created.
//
// Every compile costs seconds, so each test compiles at most once (the cache tests: three times,
// in child processes, since a module once loaded stays loaded in its process), and every test
// uses a module of its own (`salt`), so that running them in one process changes nothing.
#include <gtest/gtest.h>
#include <spawn.h>
#include <squall/backends/cpu_jit.h>
#include <squall/rhi/device.h>
#include <squall/test/device.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <spirv-tools/libspirv.hpp>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace squall::rhi {
namespace {
namespace fs = std::filesystem;
using backends::cpu::jitStats;

// values[i] = sin(float(i) * pc.scale) + sqrt(float(i)) + salt, for i < pc.count (8 per workgroup).
std::string computeAssembly(int salt) {
  return R"(
               OpCapability Shader
       %glsl = OpExtInstImport "GLSL.std.450"
               OpMemoryModel Logical GLSL450
               OpEntryPoint GLCompute %main "main" %gid %pc %out
               OpExecutionMode %main LocalSize 8 1 1
               OpName %main "main"
               OpName %Push "Push"
               OpMemberName %Push 0 "scale"
               OpMemberName %Push 1 "count"
               OpName %pc "pc"
               OpName %Output "Output"
               OpMemberName %Output 0 "values"
               OpName %out ""
               OpDecorate %gid BuiltIn GlobalInvocationId
               OpMemberDecorate %Push 0 Offset 0
               OpMemberDecorate %Push 1 Offset 4
               OpDecorate %Push Block
               OpDecorate %floats ArrayStride 4
               OpMemberDecorate %Output 0 NonReadable
               OpMemberDecorate %Output 0 Offset 0
               OpDecorate %Output Block
               OpDecorate %out DescriptorSet 0
               OpDecorate %out Binding 0
       %void = OpTypeVoid
     %fnvoid = OpTypeFunction %void
       %uint = OpTypeInt 32 0
      %uvec3 = OpTypeVector %uint 3
    %p_uvec3 = OpTypePointer Input %uvec3
        %gid = OpVariable %p_uvec3 Input
     %uint_0 = OpConstant %uint 0
     %p_uint = OpTypePointer Input %uint
      %float = OpTypeFloat 32
       %Push = OpTypeStruct %float %uint
     %p_push = OpTypePointer PushConstant %Push
         %pc = OpVariable %p_push PushConstant
        %int = OpTypeInt 32 1
      %int_1 = OpConstant %int 1
      %int_0 = OpConstant %int 0
  %p_pc_uint = OpTypePointer PushConstant %uint
 %p_pc_float = OpTypePointer PushConstant %float
       %bool = OpTypeBool
     %floats = OpTypeRuntimeArray %float
     %Output = OpTypeStruct %floats
      %p_out = OpTypePointer StorageBuffer %Output
        %out = OpVariable %p_out StorageBuffer
    %p_float = OpTypePointer StorageBuffer %float
       %salt = OpConstant %float )" +
         std::to_string(salt) + R"(
       %main = OpFunction %void None %fnvoid
      %entry = OpLabel
      %gid_x = OpAccessChain %p_uint %gid %uint_0
          %i = OpLoad %uint %gid_x
    %count_p = OpAccessChain %p_pc_uint %pc %int_1
      %count = OpLoad %uint %count_p
     %inside = OpULessThan %bool %i %count
               OpSelectionMerge %end None
               OpBranchConditional %inside %write %end
      %write = OpLabel
         %fi = OpConvertUToF %float %i
    %scale_p = OpAccessChain %p_pc_float %pc %int_0
      %scale = OpLoad %float %scale_p
          %x = OpFMul %float %fi %scale
          %s = OpExtInst %float %glsl Sin %x
          %r = OpExtInst %float %glsl Sqrt %fi
         %sr = OpFAdd %float %s %r
          %v = OpFAdd %float %sr %salt
        %dst = OpAccessChain %p_float %out %int_0 %i
               OpStore %dst %v
               OpBranch %end
        %end = OpLabel
               OpReturn
               OpFunctionEnd
)";
}

std::vector<uint32_t> assemble(const std::string& text) {
  spvtools::SpirvTools tools(SPV_ENV_VULKAN_1_2);
  std::string errors;
  tools.SetMessageConsumer([&](spv_message_level_t, const char*, const spv_position_t& p, const char* m) {
    errors += "line " + std::to_string(p.line) + ": " + m + "\n";
  });
  std::vector<uint32_t> words;
  if (!tools.Assemble(text, &words) || !tools.Validate(words)) ADD_FAILURE() << "the test's SPIR-V: " << errors;
  return words;
}

// A fresh folder inside the build tree (SQUALL_JIT_TEST_DIR), for one test.
fs::path testFolder(const std::string& name) {
  const fs::path p = fs::path(SQUALL_JIT_TEST_DIR) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

test::TestDevice cpuDevice(const fs::path& cache) {
  return test::validatedDevice({.backend = "cpu", .pipelineCache = cache.string()});
}

constexpr uint32_t kCount = 37;  // not a multiple of the workgroup size: the bounds check runs
constexpr float kScale = 0.37f;

// Runs the module on `d` and compares every value with libm's, in double, of the same float
// arguments. Tolerance: GLSL.std.450 Sin's absolute error may be 2^-11 (Vulkan 1.2 spec,
// "Precision and Operation of SPIR-V Instructions"; sqrt and the two additions add a few ulp of
// values below 7 + salt, far less than 1e-5).
void runAndCompare(Device& d, const std::vector<uint32_t>& words, const std::string& name, int salt) {
  Shader s = d.createShader(words, name);
  // Filled with a sentinel first (a new buffer's contents are undefined, as on Vulkan; Debug
  // builds poison them): what lies past pc.count must keep it.
  constexpr float kSentinel = -7.0f;
  const std::vector<float> initial(kCount + 8, kSentinel);
  Buffer out = d.createBuffer({.size = kCount * 4 + 32, .usage = kBufferStorage, .name = "jit-out"}, bytesOf(initial));
  Pipeline p = d.createPipeline(ComputePipelineDesc{.compute = s, .name = "jit"});
  CommandList cmd = d.commands("jit");
  cmd.setPipeline(p);
  cmd.bindBuffer("Output", out);
  struct {
    float scale;
    uint32_t count;
  } push{kScale, kCount};
  cmd.pushConstants(push);
  cmd.dispatch((kCount + 7) / 8, 1, 1);
  d.submit(std::move(cmd));
  const auto bytes = d.readBuffer(out, 0, kCount * 4 + 32);
  std::vector<float> got(kCount + 8);
  std::memcpy(got.data(), bytes.data(), bytes.size());
  for (uint32_t i = 0; i < kCount; ++i) {
    const float fi = float(i);
    const double expected = std::sin(double(fi * kScale)) + std::sqrt(double(fi)) + salt;
    EXPECT_NEAR(got[i], expected, 1.0 / 2048 + 1e-5) << name << " values[" << i << "]";
  }
  for (uint32_t i = kCount; i < kCount + 8; ++i) EXPECT_EQ(got[i], kSentinel) << "values[" << i << "] past pc.count";
}

TEST(CpuJit, RunTimeSpirvIsCompiledCachedAndMatchesTheMaths) {
  const fs::path cache = testFolder("maths");
  const auto before = jitStats();
  auto d = cpuDevice(cache);
  runAndCompare(*d, assemble(computeAssembly(1)), "run-time.comp", 1);
  const auto after = jitStats();
  EXPECT_EQ(after.compiles - before.compiles, 1u);
  EXPECT_EQ(after.degraded, before.degraded);
  // One entry: the shared object and its manifest, nothing left over.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(cache)) names.push_back(e.path().extension().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{".manifest", ".so"}));
  // The same module again in this process: loaded already, neither compiled nor read again.
  Shader again = d->createShader(assemble(computeAssembly(1)), "run-time-again.comp");
  EXPECT_TRUE(again);
  EXPECT_EQ(jitStats().compiles, after.compiles);
  EXPECT_EQ(jitStats().cacheLoads, after.cacheLoads);
}

// The cache across processes: this executable again, running only the child test below.
struct ChildStats {
  uint64_t compiles = ~0ull, cacheLoads = ~0ull, rebuilt = ~0ull;
};
ChildStats runChild(const fs::path& cache, const fs::path& stats) {
  const std::string folderEnv = "SQUALL_JIT_TEST_FOLDER=" + cache.string();
  const std::string statsEnv = "SQUALL_JIT_TEST_STATS=" + stats.string();
  std::vector<std::string> env{folderEnv, statsEnv};
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "SQUALL_JIT_TEST_", 16) != 0 && std::strncmp(*e, "GTEST_", 6) != 0) env.push_back(*e);
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::string exe = fs::read_symlink("/proc/self/exe").string();
  std::string filter = "--gtest_filter=CpuJitChild.DISABLED_CreateAndRun", disabled = "--gtest_also_run_disabled_tests";
  char* argv[] = {exe.data(), filter.data(), disabled.data(), nullptr};
  pid_t pid = 0;
  ChildStats s;
  if (posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv, envp.data()) != 0) {
    ADD_FAILURE() << "cannot run " << exe;
    return s;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the child test failed (status " << status << ")";
  std::ifstream in(stats);
  in >> s.compiles >> s.cacheLoads >> s.rebuilt;
  return s;
}

TEST(CpuJitChild, DISABLED_CreateAndRun) {
  const char* folder = std::getenv("SQUALL_JIT_TEST_FOLDER");
  const char* stats = std::getenv("SQUALL_JIT_TEST_STATS");
  if (!folder || !stats) GTEST_SKIP() << "run by CpuJit.CacheHitsAndCorruptEntries";
  auto d = cpuDevice(folder);
  runAndCompare(*d, assemble(computeAssembly(2)), "cached.comp", 2);
  const auto s = jitStats();
  std::ofstream(stats) << s.compiles << " " << s.cacheLoads << " " << s.rebuilt << "\n";
}

TEST(CpuJit, CacheHitsAndCorruptEntries) {
  const fs::path cache = testFolder("cache"), stats = cache.parent_path() / "cache-stats.txt";
  // A cold cache compiles; a warm one loads without compiling.
  ChildStats cold = runChild(cache, stats);
  EXPECT_EQ(cold.compiles, 1u);
  EXPECT_EQ(cold.cacheLoads, 0u);
  ChildStats warm = runChild(cache, stats);
  EXPECT_EQ(warm.compiles, 0u) << "the second process compiled again";
  EXPECT_EQ(warm.cacheLoads, 1u);
  EXPECT_EQ(warm.rebuilt, 0u);
  // A corrupt shared object (bytes changed in place, size kept): detected, rebuilt, never loaded.
  fs::path so;
  for (const auto& e : fs::directory_iterator(cache))
    if (e.path().extension() == ".so") so = e.path();
  ASSERT_FALSE(so.empty());
  {
    std::fstream f(so, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(fs::file_size(so) / 2));
    const char garbage[64] = {'c', 'o', 'r', 'r', 'u', 'p', 't'};
    f.write(garbage, sizeof garbage);
  }
  ChildStats corrupt = runChild(cache, stats);
  EXPECT_EQ(corrupt.rebuilt, 1u);
  EXPECT_EQ(corrupt.compiles, 1u);
  EXPECT_EQ(corrupt.cacheLoads, 0u);
}

TEST(CpuJit, AnUnwritableCacheFolderDegradesToMemory) {
  // A folder below a regular file can be neither created nor written, even by root.
  const fs::path base = testFolder("unwritable"), file = base / "a-file", tmp = base / "tmp";
  std::ofstream(file) << "not a folder";
  fs::create_directories(tmp);
  const char* oldTmp = std::getenv("TMPDIR");
  const std::string saved = oldTmp ? oldTmp : "";
  setenv("TMPDIR", tmp.c_str(), 1);  // the temporary folder it compiles in: here, to see it go
  const auto before = jitStats();
  {
    auto d = cpuDevice(file / "cache");
    runAndCompare(*d, assemble(computeAssembly(3)), "uncached.comp", 3);
  }
  if (oldTmp)
    setenv("TMPDIR", saved.c_str(), 1);
  else
    unsetenv("TMPDIR");
  const auto after = jitStats();
  EXPECT_EQ(after.compiles - before.compiles, 1u);
  EXPECT_EQ(after.degraded - before.degraded, 1u);
  EXPECT_NE(after.lastNote.find((file / "cache").string()), std::string::npos) << after.lastNote;
  EXPECT_NE(after.lastNote.find("in memory"), std::string::npos) << after.lastNote;
  EXPECT_TRUE(fs::is_empty(tmp)) << "the temporary folder was left behind";
}

// Runs createShader expecting an error; returns its message.
std::string creationError(const std::vector<uint32_t>& words, const std::string& name) {
  auto d = cpuDevice(testFolder("errors"));
  try {
    Shader s = d->createShader(words, name);
    (void)s;
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "createShader accepted " << name;
  return "";
}

TEST(CpuJit, NoCompilerIsAClearErrorAtCreation) {
  setenv("SQUALL_CPU_CXX", "/nonexistent/c++", 1);
  const auto before = jitStats();
  const std::string what = creationError(assemble(computeAssembly(4)), "no-compiler.comp");
  unsetenv("SQUALL_CPU_CXX");
  EXPECT_NE(what.find("shader 'no-compiler.comp'"), std::string::npos) << what;
  EXPECT_NE(what.find("'/nonexistent/c++' was not found"), std::string::npos) << what;
  EXPECT_EQ(jitStats().compiles, before.compiles);
}

TEST(CpuJit, ACompilerFailureReportsItsFirstError) {
  // A compiler that fails as GCC does: a note, then two errors; the first is reported.
  const fs::path dir = testFolder("bad-compiler"), cxx = dir / "bad-c++";
  std::ofstream(cxx) << "#!/bin/sh\n"
                        "[ \"$1\" = --version ] && { echo 'bad-c++ 1.0'; exit 0; }\n"
                        "echo 'In file included from x.cpp:1:' >&2\n"
                        "echo 'x.cpp:3:7: error: expected the first error' >&2\n"
                        "echo 'x.cpp:9:1: error: the second error' >&2\n"
                        "exit 1\n";
  fs::permissions(cxx, fs::perms::owner_all);
  setenv("SQUALL_CPU_CXX", cxx.c_str(), 1);
  const std::string what = creationError(assemble(computeAssembly(5)), "bad-compile.comp");
  unsetenv("SQUALL_CPU_CXX");
  EXPECT_NE(what.find("shader 'bad-compile.comp'"), std::string::npos) << what;
  EXPECT_NE(what.find("x.cpp:3:7: error: expected the first error"), std::string::npos) << what;
  EXPECT_EQ(what.find("the second error"), std::string::npos) << what;
}

TEST(CpuJit, AModuleOutsideTheSubsetIsRefusedNamingTheConstruct) {
  // A specialization constant (the runtime has none): refused before any compiler runs.
  std::string text = computeAssembly(6);
  const std::string salt = "%salt = OpConstant %float 6";
  text.replace(text.find(salt), salt.size(), "%salt = OpSpecConstant %float 6");
  text.replace(text.find("OpDecorate %out Binding 0"), 0, "OpDecorate %salt SpecId 0\n               ");
  setenv("SQUALL_CPU_CXX", "/nonexistent/c++", 1);  // would fail differently had it got that far
  const std::string what = creationError(assemble(text), "spec-constant.comp");
  unsetenv("SQUALL_CPU_CXX");
  EXPECT_NE(what.find("shader 'spec-constant.comp'"), std::string::npos) << what;
  EXPECT_NE(what.find("specialization constants is not supported"), std::string::npos) << what;
}

}  // namespace
}  // namespace squall::rhi
