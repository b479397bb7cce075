// squall_cpu_translate <out.cpp> <shader name> <module.spv>
//
// Translates one validated SPIR-V module to C++ for the CPU backend at build time (see
// cmake/SquallShaders.cmake): a thin main over the translator library (translate/translate.h).
// A construct the runtime does not execute fails the build, naming the shader and the construct.
#include "translate.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: squall_cpu_translate <out.cpp> <shader name> <module.spv>\n";
    return 2;
  }
  const std::string name = argv[2];
  try {
    std::ifstream in(argv[3], std::ios::binary);
    if (!in) throw std::runtime_error(std::string("cannot read ") + argv[3]);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() % 4 != 0 || bytes.empty()) throw std::runtime_error(std::string(argv[3]) + " is not SPIR-V");
    std::vector<uint32_t> words(bytes.size() / 4);
    std::memcpy(words.data(), bytes.data(), bytes.size());
    const std::string code = squall::cpu::translate::translateModule(words, name);
    std::ofstream out(argv[1], std::ios::binary);
    out << code;
    if (!out) throw std::runtime_error(std::string("cannot write ") + argv[1]);
  } catch (const std::exception& e) {
    const std::string what = e.what();
    std::cerr << "squall_cpu_translate: " << (what.rfind("shader '", 0) == 0 ? "" : "shader '" + name + "': ") << what
              << "\n";
    return 1;
  }
  return 0;
}
