// SPIR-V at run time: a module with no build-time translation is translated (translate/), compiled
// by the system's C++ compiler into a shared object, loaded (dlopen) and registered, and cached
// on disk (see jit.h and squall/backends/cpu_jit.h).
//
// Why the C++ compiler and not an LLVM JIT (ORC): the translator's output is C++ against the
// runtime's headers (GLM, templates, std::atomic_ref), which only a C++ front end compiles; an
// LLVM JIT would need clang's front end linked in (libclang-cpp, ~100 MB, a second compiler
// version beside the build's) to get from that C++ to IR, and the code would then differ from
// the build-time translations (GCC -O3). The system compiler is the one the build used, the
// shared object is the same code a build-time translation becomes, and the on-disk cache
// amortizes its seconds per shader to one load per process.
//
// A cache entry is two files in the pipeline-cache folder, named by a key: FNV-1a 64 of the C++
// source (which names the SPIR-V's hash and the shader) and FNV-1a 64 of the ABI (this file's
// entry version, the compiler's path and `--version`, the flags, and the contents of the headers
// the source is compiled against). `<key>.so` is the shared object, `<key>.manifest` names what
// it was built from and its size and checksum (FNV-1a 64 of its bytes). An entry whose manifest
// does not match (foreign: another ABI, another source; corrupt: truncated, other bytes) is
// rebuilt and never loaded. Files are written under temporary names and renamed into place
// (rename(2) is atomic within a folder), so processes sharing a folder see whole entries.
#include "jit.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <spawn.h>
#include <squall/backends/cpu_jit.h>
#include <squall/rhi/types.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

#include "jit_config.h"  // generated: the build's compiler, flags and header folders
#include "translate.h"

extern char** environ;

namespace squall::backends::cpu {
namespace fs = std::filesystem;
using squall::Error;

namespace {

constexpr const char* kEntryVersion = "squall-cpu-jit 1";  // bump when the entry format changes

uint64_t fnv1a(const void* data, size_t bytes, uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex(uint64_t v) {
  char s[17];
  std::snprintf(s, sizeof s, "%016llx", static_cast<unsigned long long>(v));
  return s;
}

bool readFile(const fs::path& p, std::string& out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  out = s.str();
  return bool(in) || in.eof();
}

bool writeFile(const fs::path& p, const std::string& data) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << data;
  out.close();
  return bool(out);
}

std::atomic<uint64_t> g_compiles{0}, g_cacheLoads{0}, g_rebuilt{0}, g_degraded{0};

struct State {
  std::recursive_mutex mutex;
  std::string lastNote;
  std::map<std::string, bool> notedFolders;  // folders whose degradation was already noted
  std::map<std::string, std::string> compilerIdentity;
  uint64_t tempCounter = 0;
};
State& state() {
  static State s;
  return s;
}

// The compiler: SQUALL_CPU_CXX, else the one that built squall (jit_config.h).
std::string compilerPath() {
  const char* env = std::getenv("SQUALL_CPU_CXX");
  return env && *env ? env : jitconfig::kCompiler;
}

// `name` as execvp would find it, or empty.
std::string resolveExecutable(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

// Runs argv[0] with its output (stdout and stderr) into `log`; the exit status, or -1.
int run(const std::vector<std::string>& argv, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A private temporary folder, removed with its contents when this goes.
struct TempDir {
  fs::path path;
  TempDir() {
    std::error_code ec;
    fs::path base = fs::temp_directory_path(ec);
    if (ec) base = "/tmp";
    std::string tmpl = (base / "squall-cpu-jit-XXXXXX").string();
    if (!::mkdtemp(tmpl.data()))
      throw Error("cpu backend: cannot create a temporary folder in " + base.string() + ": " + std::strerror(errno));
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

// The compiler's first line of `--version` (the ABI names the compiler's version, not just its path).
std::string compilerIdentity(const std::string& cxx) {
  State& s = state();
  if (auto it = s.compilerIdentity.find(cxx); it != s.compilerIdentity.end()) return it->second;
  TempDir tmp;
  std::string out;
  if (run({cxx, "--version"}, tmp.path / "version.txt") == 0) readFile(tmp.path / "version.txt", out);
  out = out.substr(0, out.find('\n'));
  s.compilerIdentity[cxx] = out;
  return out;
}

std::vector<std::string> compileFlags() {
  std::vector<std::string> flags(std::begin(jitconfig::kFlags), std::end(jitconfig::kFlags));
  for (const char* dir : jitconfig::kIncludeDirs)
    if (*dir) flags.push_back(std::string("-I") + dir);
  for (const char* def : jitconfig::kDefines)
    if (*def) flags.push_back(std::string("-D") + def);
  return flags;
}

// What an entry was compiled against, as one string (hashed into the key, written in the manifest).
std::string abiDescription(const std::string& cxx) {
  std::string abi = std::string(kEntryVersion) + "\ncompiler " + cxx + "\nversion " + compilerIdentity(cxx) + "\nflags";
  for (const auto& f : compileFlags()) abi += " " + f;
  // The headers the generated code is compiled against (the runtime's and the rhi's): their
  // contents, in path order, so an edited header makes every older entry foreign.
  uint64_t h = fnv1a(nullptr, 0);
  for (const char* dir : jitconfig::kAbiDirs) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec))
      if (it->is_regular_file(ec)) files.push_back(it->path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      std::string text;
      readFile(f, text);
      const std::string name = f.string();
      h = fnv1a(name.data(), name.size(), h);
      h = fnv1a(text.data(), text.size(), h);
    }
  }
  abi += "\nheaders " + hex(h);
  return abi;
}

// A manifest: what the entry was built from, then the shared object it is in (its file name in
// the folder: its own, or a bundle's compiled with other modules) with its size and checksum.
std::string manifestHead(const std::string& abi, uint64_t spirvHash, size_t words) {
  std::ostringstream m;
  m << abi << "\nspirv " << hex(spirvHash) << " " << words << "\n";
  return m.str();
}
std::string soLine(const std::string& file, const std::string& so) {
  return "so " + file + " " + std::to_string(so.size()) + " " + hex(fnv1a(so.data(), so.size())) + "\n";
}

// The first diagnostic line of a compiler log that says "error" (GCC and Clang: "file:line:col:
// error: ..."; "fatal error"), but not the linker driver's summary ("collect2: error: ld
// returned 1"), which comes after the linker's own line ("ld: cannot open output file ...");
// else the linker's line; else the first non-empty line.
std::string firstError(const std::string& log) {
  std::istringstream in(log);
  std::string first, linker;
  for (std::string line; std::getline(in, line);) {
    if (first.empty() && !line.empty()) first = line;
    if (linker.empty() && line.find("ld: ") != std::string::npos) linker = line;
    if (line.find("error") != std::string::npos && line.rfind("collect2:", 0) != 0) return line;
  }
  return !linker.empty() ? linker : first.empty() ? "(no output)" : first;
}

void note(const std::string& folder, const std::string& text) {
  State& s = state();
  s.lastNote = text;
  if (!s.notedFolders.emplace(folder, true).second) return;
  std::cerr << "squall: " << text << "\n";
}

// Loads `so` (already verified), and returns the module it registered for `words`.
const squall::cpu::ShaderModule* load(const fs::path& so, std::span<const uint32_t> words, std::string& error) {
  void* handle = ::dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* e = ::dlerror();
    error = e ? e : "dlopen failed";
    return nullptr;
  }
  // Never closed: the registry and every shader created from it point into it.
  const squall::cpu::ShaderModule* m = squall::cpu::findModule(words.data(), words.size());
  if (!m) error = so.string() + " did not register a module for this SPIR-V";
  return m;
}

}  // namespace

JitStats jitStats() {
  JitStats s;
  s.compiles = g_compiles;
  s.cacheLoads = g_cacheLoads;
  s.rebuilt = g_rebuilt;
  s.degraded = g_degraded;
  std::lock_guard lock(state().mutex);
  s.lastNote = state().lastNote;
  return s;
}

std::string defaultPipelineCache() {
  // XDG Base Directory Specification: $XDG_CACHE_HOME if set and absolute, else $HOME/.cache.
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && x[0] == '/') return std::string(x) + "/squall/cpu";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/squall/cpu";
  return (fs::temp_directory_path() / "squall-cache" / "cpu").string();
}

namespace jit {
namespace {

// One module on its way to native code.
struct Pending {
  std::span<const uint32_t> words;
  std::string name, source, key;
  uint64_t spirvHash = 0;
};

// Translated under a name of the SPIR-V's own ("spirv-<hash>"), not the shader's: the created
// shader takes its name from the rhi (CpuDriver::createShader), and one entry then serves the
// same module under every name (Amber's scripts name their PASSTHROUGH shaders variously).
// Errors name the shader.
Pending translate(std::span<const uint32_t> words, const std::string& name) {
  Pending p{words, name, {}, {}, squall::cpu::moduleHash(words.data(), words.size())};
  namespace tr = squall::cpu::translate;
  const std::string canonical = "spirv-" + hex(p.spirvHash);
  try {
    p.source = tr::translateModule(std::vector<uint32_t>(words.begin(), words.end()), canonical);
  } catch (const tr::UnsupportedConstruct& e) {
    throw Error(std::string("cpu backend: ") + tr::UnsupportedConstruct(name, e.construct).what());
  } catch (const std::exception& e) {
    std::string what = e.what();
    const std::string prefix = "shader '" + canonical + "': ";
    if (what.rfind(prefix, 0) == 0) what = what.substr(prefix.size());
    throw Error("cpu backend: shader '" + name + "': " + what);
  }
  return p;
}

// The entry's key: its C++ source and what it is compiled against.
void setKey(Pending& p, const std::string& abi) {
  p.key = hex(fnv1a(p.source.data(), p.source.size())) + hex(fnv1a(abi.data(), abi.size()));
}

// The compiler, or a clear error naming the shader.
std::string compilerFor(const std::string& shader) {
  const std::string cxxName = compilerPath();
  const std::string cxx = resolveExecutable(cxxName);
  if (cxx.empty())
    throw Error("cpu backend: shader '" + shader +
                "': has no build-time translation and must be compiled at run time, but the C++ compiler '" + cxxName +
                "' was not found (set SQUALL_CPU_CXX to a C++20 compiler; the default is the one that built squall, " +
                jitconfig::kCompiler + ")");
  return cxx;
}

// The pipeline-cache folder, or empty when it cannot be created or written (noted once).
fs::path usableFolder(const std::string& cacheFolder) {
  State& st = state();
  const fs::path folder = cacheFolder.empty() ? fs::path(defaultPipelineCache()) : fs::path(cacheFolder);
  std::error_code ec;
  fs::create_directories(folder, ec);
  const fs::path probe = folder / (".probe-" + std::to_string(::getpid()) + "-" + std::to_string(st.tempCounter++));
  const bool ok = !ec && writeFile(probe, "");
  std::error_code ignored;
  fs::remove(probe, ignored);
  if (ok) return folder;
  ++g_degraded;
  note(folder.string(), "cpu backend: the pipeline-cache folder '" + folder.string() + "' cannot be written (" +
                            (ec ? ec.message() : std::string("cannot create a file there")) +
                            "): shaders compiled at run time are kept in memory only");
  return {};
}

// The shared object of a whole, matching entry of `p` in `folder`, or empty: none, or one that
// is corrupt or foreign (`bad` set: it is rebuilt, never loaded).
fs::path validEntry(const fs::path& folder, const Pending& p, const std::string& abi, bool& bad) {
  bad = false;
  std::string manifest;
  if (!readFile(folder / (p.key + ".manifest"), manifest)) return {};
  bad = true;
  const std::string head = manifestHead(abi, p.spirvHash, p.words.size());
  if (manifest.compare(0, head.size(), head) != 0) return {};  // foreign: another ABI, shader or module
  std::istringstream tail(manifest.substr(head.size()));
  std::string word, file;
  if (!(tail >> word >> file) || word != "so" || file.find('/') != std::string::npos) return {};
  std::string so;
  if (!readFile(folder / file, so) || manifest.substr(head.size()) != soLine(file, so)) return {};  // corrupt
  bad = false;
  return folder / file;
}

// Compiles `modules` into one shared object `file` in `folder` (all or nothing), and (when
// `manifests`) writes each module's manifest naming it.
// The modules of a bundle that `log`'s "shaders.cpp:LINE:" errors fall in (by their line ranges).
std::vector<size_t> modulesWithErrors(const std::vector<Pending>& modules, const std::string& log) {
  std::vector<size_t> firstLine;  // 1-based line each module's source starts at
  size_t line = 1;
  for (const auto& m : modules) {
    firstLine.push_back(line);
    line += size_t(std::count(m.source.begin(), m.source.end(), '\n')) + 1;
  }
  std::vector<size_t> bad;
  std::istringstream in(log);
  for (std::string l; std::getline(in, l);) {
    const auto at = l.find("shaders.cpp:");
    if (at == std::string::npos || l.find("error") == std::string::npos) continue;
    const size_t n = std::strtoul(l.c_str() + at + 12, nullptr, 10);
    if (n == 0) continue;
    const size_t i = size_t(std::upper_bound(firstLine.begin(), firstLine.end(), n) - firstLine.begin()) - 1;
    if (std::find(bad.begin(), bad.end(), i) == bad.end()) bad.push_back(i);
  }
  return bad;
}

struct CompileFailure : Error {
  CompileFailure(const std::string& what, std::vector<size_t> modules) : Error(what), failing(std::move(modules)) {}
  std::vector<size_t> failing;  // the modules the errors are in (a bundle's)
};

void compile(const std::vector<Pending>& modules, const fs::path& folder, const std::string& file, bool manifests,
             const std::string& cxx, const std::string& abi) {
  State& st = state();
  const std::string who = modules.size() == 1
                              ? "shader '" + modules[0].name + "'"
                              : std::to_string(modules.size()) + " shaders ('" + modules[0].name + "', ...)";
  TempDir work;
  const fs::path cpp = work.path / "shaders.cpp", log = work.path / "compile.log";
  std::string source;
  for (const auto& m : modules) source += m.source + "\n";  // one namespace per module's hash
  if (!writeFile(cpp, source)) throw Error("cpu backend: " + who + ": cannot write " + cpp.string());
  const std::string tmpTag = ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(st.tempCounter++);
  const fs::path soTmp = folder / (file + tmpTag);
  std::vector<std::string> argv{cxx};
  for (auto& f : compileFlags()) argv.push_back(f);
  for (const char* f : {"-fPIC", "-shared", "-w", "-o"}) argv.push_back(f);
  argv.push_back(soTmp.string());
  argv.push_back(cpp.string());
  const int rc = run(argv, log);
  std::error_code ec;
  if (rc != 0) {
    fs::remove(soTmp, ec);
    std::string out;
    readFile(log, out);
    const auto failing = modulesWithErrors(modules, out);
    const std::string named = failing.size() == 1 ? "shader '" + modules[failing[0]].name + "'" : who;
    throw CompileFailure("cpu backend: " + named + ": the C++ compiler (" + cxx + ") failed on its translation" +
                             (rc < 0 ? " (could not run it)" : " (exit status " + std::to_string(rc) + ")") + ": " +
                             firstError(out),
                         failing);
  }
  std::string so;
  if (!readFile(soTmp, so)) throw Error("cpu backend: " + who + ": the compiler wrote no " + soTmp.string());
  fs::rename(soTmp, folder / file, ec);
  if (ec) throw Error("cpu backend: " + who + ": cannot move " + soTmp.string() + " into place: " + ec.message());
  if (!manifests) return;
  for (const auto& m : modules) {
    // Written last, renamed in: a manifest names only a shared object that is whole.
    const fs::path manifestTmp = folder / (m.key + ".manifest" + tmpTag);
    if (writeFile(manifestTmp, manifestHead(abi, m.spirvHash, m.words.size()) + soLine(file, so)))
      fs::rename(manifestTmp, folder / (m.key + ".manifest"), ec);
    if (ec) fs::remove(manifestTmp, ec);  // an entry without its manifest is never loaded
  }
}

}  // namespace

const squall::cpu::ShaderModule* obtain(std::span<const uint32_t> words, const std::string& name,
                                        const std::string& cacheFolder) {
  State& st = state();
  std::lock_guard lock(st.mutex);
  // Compiled in, or loaded earlier in this process (by any device).
  if (const auto* m = squall::cpu::findModule(words.data(), words.size())) return m;

  // Refused before anything else when outside the subset (naming the shader and the construct).
  Pending p = translate(words, name);
  const std::string cxx = compilerFor(name);
  const std::string abi = abiDescription(cxx);
  setKey(p, abi);
  const std::string prefix = "cpu backend: shader '" + name + "': ";

  const fs::path folder = usableFolder(cacheFolder);
  std::string error;
  if (!folder.empty()) {
    bool bad = false;
    if (const fs::path so = validEntry(folder, p, abi, bad); !so.empty()) {
      if (const auto* mod = load(so, words, error)) {
        ++g_cacheLoads;
        return mod;
      }
      bad = true;  // whole but not loadable here: compiled again
    }
    if (bad) ++g_rebuilt;
    compile({p}, folder, p.key + ".so", true, cxx, abi);
    const auto* mod = load(folder / (p.key + ".so"), words, error);
    if (!mod) throw Error(prefix + "its compiled code cannot be loaded: " + error);
    ++g_compiles;
    return mod;
  }
  // No usable folder: compiled in a temporary one, removed once loaded (the mapping stays).
  TempDir memory;
  compile({p}, memory.path, p.key + ".so", false, cxx, abi);
  const auto* mod = load(memory.path / (p.key + ".so"), words, error);
  if (!mod) throw Error(prefix + "its compiled code cannot be loaded: " + error);
  ++g_compiles;
  return mod;
}

}  // namespace jit

size_t precompileShaders(const std::vector<ShaderSource>& shaders, const std::string& cacheFolder) {
  State& st = state();
  std::lock_guard lock(st.mutex);
  if (shaders.empty()) return 0;
  const fs::path folder = jit::usableFolder(cacheFolder);
  if (folder.empty()) return 0;  // nothing to keep them in: each is compiled when created
  std::string cxx, abi;
  std::vector<jit::Pending> todo;
  std::vector<uint64_t> seen;
  for (const auto& s : shaders) {
    const std::span<const uint32_t> words(s.words);
    if (squall::cpu::findModule(words.data(), words.size())) continue;  // compiled in
    jit::Pending p = jit::translate(words, s.name);
    if (cxx.empty()) {
      cxx = jit::compilerFor(s.name);
      abi = abiDescription(cxx);
    }
    jit::setKey(p, abi);
    bool bad = false;
    if (!jit::validEntry(folder, p, abi, bad).empty()) continue;  // cached already
    if (bad) ++g_rebuilt;
    // One module per SPIR-V hash in a bundle: each translation is a namespace named by it.
    if (std::find(seen.begin(), seen.end(), p.spirvHash) != seen.end()) continue;
    seen.push_back(p.spirvHash);
    todo.push_back(std::move(p));
  }
  if (todo.empty()) return 0;
  // A module the compiler fails on (a translator gap) leaves the bundle, which is compiled again
  // without it: it fails again, alone, when it is created (naming it and the compiler's error).
  for (int attempt = 0; attempt < 3 && !todo.empty(); ++attempt) {
    std::string keys;
    for (const auto& p : todo) keys += p.key;
    try {
      jit::compile(todo, folder, "bundle-" + hex(fnv1a(keys.data(), keys.size())) + ".so", true, cxx, abi);
      g_compiles += 1;
      return todo.size();
    } catch (const jit::CompileFailure& e) {
      if (e.failing.empty()) throw;  // not one module's: the compiler, the headers, the folder
      std::vector<jit::Pending> rest;
      for (size_t i = 0; i < todo.size(); ++i)
        if (std::find(e.failing.begin(), e.failing.end(), i) == e.failing.end()) rest.push_back(std::move(todo[i]));
      todo = std::move(rest);
    }
  }
  return 0;
}

}  // namespace squall::backends::cpu
